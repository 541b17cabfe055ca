// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkOBufferToPolyData
 * @brief   The samples of an O-buffer as a plain vtkPolyData: decoded positions and every
 *          per-sample attribute.
 *
 * Positions are decoded in double precision (OutputPointsPrecision chooses what is stored).
 * The O-buffer's own arrays (offsets, local indices, grid and brick tables) are left out unless
 * PassOBufferArrays is on, so the output is an ordinary point cloud for any VTK filter.
 * The input may be a vtkOBuffer or a vtkPolyData carrying the O-buffer arrays.
 */
#ifndef vtkOBufferToPolyData_h
#define vtkOBufferToPolyData_h

#include "vtkOBufferFiltersModule.h" // for export macro
#include "vtkPolyDataAlgorithm.h"

class VTKOBUFFERFILTERS_EXPORT vtkOBufferToPolyData : public vtkPolyDataAlgorithm
{
public:
  static vtkOBufferToPolyData* New();
  vtkTypeMacro(vtkOBufferToPolyData, vtkPolyDataAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// One vertex cell per sample, so that VTK's mappers draw them. Default on.
  vtkSetMacro(GenerateVertices, bool);
  vtkGetMacro(GenerateVertices, bool);
  vtkBooleanMacro(GenerateVertices, bool);
  ///@}

  ///@{
  /// Keep the O-buffer's own arrays in the output. Default off.
  vtkSetMacro(PassOBufferArrays, bool);
  vtkGetMacro(PassOBufferArrays, bool);
  vtkBooleanMacro(PassOBufferArrays, bool);
  ///@}

  ///@{
  /// vtkAlgorithm::SINGLE_PRECISION or DOUBLE_PRECISION (and DEFAULT_PRECISION, which is
  /// double: the precision positions are decoded in). Default DEFAULT_PRECISION.
  vtkSetClampMacro(OutputPointsPrecision, int, SINGLE_PRECISION, DEFAULT_PRECISION);
  vtkGetMacro(OutputPointsPrecision, int);
  ///@}

protected:
  vtkOBufferToPolyData();
  ~vtkOBufferToPolyData() override;

  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  bool GenerateVertices = true;
  bool PassOBufferArrays = false;
  int OutputPointsPrecision = DEFAULT_PRECISION;

private:
  vtkOBufferToPolyData(const vtkOBufferToPolyData&) = delete;
  void operator=(const vtkOBufferToPolyData&) = delete;
};

#endif
