// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkOBufferReader
 * @brief   Read a `.obuf` file (format in OBufferFileFormat.h) into a vtkOBuffer.
 *
 * The reader checks everything before it trusts it: magic, version, header and section CRCs,
 * sizes against the sample counts and the bytes left in the file (so a lying count cannot make
 * it allocate more than the file could hold), the zlib streams, and the O-buffer structure
 * itself. A corrupt, truncated or hostile file gives an error and an empty output, never a
 * partial O-buffer. Progress events follow the sections read (bricks, local indices, offsets,
 * each attribute array) and end at 1 once the output is set.
 */
#ifndef vtkOBufferReader_h
#define vtkOBufferReader_h

#include "vtkOBufferAlgorithm.h"
#include "vtkOBufferIOModule.h" // for export macro

#include <string>

class VTKOBUFFERIO_EXPORT vtkOBufferReader : public vtkOBufferAlgorithm
{
public:
  static vtkOBufferReader* New();
  vtkTypeMacro(vtkOBufferReader, vtkOBufferAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// The file to read.
  vtkSetStringMacro(FileName);
  vtkGetStringMacro(FileName);
  ///@}

  ///@{
  /// Read from InputString instead of the file (for in-memory data and fuzzing).
  vtkSetMacro(ReadFromInputString, bool);
  vtkGetMacro(ReadFromInputString, bool);
  vtkBooleanMacro(ReadFromInputString, bool);
  void SetInputString(const char* data, int length);
#ifndef __VTK_WRAP__
  void SetInputString(const std::string& data);
#endif
  ///@}

  /// 1 when the file starts with the .obuf magic, else 0 (ParaView's reader factory asks).
  static int CanReadFile(const char* fileName);

  /// Why the last read failed ("" after a good read).
  const char* GetLastError() const { return this->LastError.c_str(); }

protected:
  vtkOBufferReader();
  ~vtkOBufferReader() override;

  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  char* FileName = nullptr;
  bool ReadFromInputString = false;
  std::string InputString;
  std::string LastError;

private:
  vtkOBufferReader(const vtkOBufferReader&) = delete;
  void operator=(const vtkOBufferReader&) = delete;
};

#endif
