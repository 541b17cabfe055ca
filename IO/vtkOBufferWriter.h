// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkOBufferWriter
 * @brief   Write an O-buffer to a `.obuf` file (format in OBufferFileFormat.h).
 *
 * Offsets are bit-packed at the O-buffer's bits per axis and local indices at 12 bits, then
 * every section is byte-shuffled and zlib-compressed (CompressionLevel 0 stores it as is).
 * Every numeric per-sample array is written; string and bit arrays are skipped with a warning.
 * vtkOBufferReader reads the file back bit-exactly.
 */
#ifndef vtkOBufferWriter_h
#define vtkOBufferWriter_h

#include "vtkOBufferIOModule.h" // for export macro
#include "vtkWriter.h"

#include <string>

class VTKOBUFFERIO_EXPORT vtkOBufferWriter : public vtkWriter
{
public:
  static vtkOBufferWriter* New();
  vtkTypeMacro(vtkOBufferWriter, vtkWriter);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// The file to write.
  vtkSetStringMacro(FileName);
  vtkGetStringMacro(FileName);
  ///@}

  ///@{
  /// zlib level 0 (no compression) .. 9. Default 6, zlib's own default.
  vtkSetClampMacro(CompressionLevel, int, 0, 9);
  vtkGetMacro(CompressionLevel, int);
  ///@}

  ///@{
  /// Write into a string (GetOutputString) instead of a file.
  vtkSetMacro(WriteToOutputString, bool);
  vtkGetMacro(WriteToOutputString, bool);
  vtkBooleanMacro(WriteToOutputString, bool);
  ///@}
  const std::string& GetOutputString() const { return this->OutputString; }

protected:
  vtkOBufferWriter();
  ~vtkOBufferWriter() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  void WriteData() override;

  char* FileName = nullptr;
  int CompressionLevel = 6;
  bool WriteToOutputString = false;
  std::string OutputString;

private:
  vtkOBufferWriter(const vtkOBufferWriter&) = delete;
  void operator=(const vtkOBufferWriter&) = delete;
};

#endif
