// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkOBufferAlgorithm
 * @brief   Superclass of algorithms whose outputs are vtkOBuffer.
 *
 * vtkDataObjectTypes cannot make a vtkOBuffer (it knows only VTK's own types), so the outputs
 * are created here in RequestDataObject. Inputs and outputs are typed vtkPolyData for the
 * pipeline and for ParaView's domains (see vtkOBuffer); an O-buffer input, or a plain
 * vtkPolyData carrying the O-buffer arrays, is adopted with vtkOBuffer::Adopt().
 */
#ifndef vtkOBufferAlgorithm_h
#define vtkOBufferAlgorithm_h

#include "vtkOBufferDataModelModule.h" // for export macro
#include "vtkPolyDataAlgorithm.h"

class vtkOBuffer;

class VTKOBUFFERDATAMODEL_EXPORT vtkOBufferAlgorithm : public vtkPolyDataAlgorithm
{
public:
  vtkTypeMacro(vtkOBufferAlgorithm, vtkPolyDataAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// The output O-buffer of a port (GetOutput hides vtkPolyDataAlgorithm's, which returns the
  /// same object as a vtkPolyData).
  vtkOBuffer* GetOBufferOutput(int port = 0);
  vtkOBuffer* GetOutput() { return this->GetOBufferOutput(0); }
  vtkOBuffer* GetOutput(int port) { return this->GetOBufferOutput(port); }
  ///@}

  vtkTypeBool ProcessRequest(
    vtkInformation* request, vtkInformationVector** inInfo, vtkInformationVector* outInfo) override;

protected:
  vtkOBufferAlgorithm();
  ~vtkOBufferAlgorithm() override;

  /// Put a vtkOBuffer on every output port that does not hold one yet.
  virtual int RequestDataObject(
    vtkInformation* request, vtkInformationVector** inInfo, vtkInformationVector* outInfo);

private:
  vtkOBufferAlgorithm(const vtkOBufferAlgorithm&) = delete;
  void operator=(const vtkOBufferAlgorithm&) = delete;
};

#endif
