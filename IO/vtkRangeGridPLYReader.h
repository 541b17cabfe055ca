// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkRangeGridPLYReader
 * @brief   Read a range image stored as a PLY file with a `range_grid` element (the Stanford
 *          range scans, e.g. the ten Cyberware scans of the bunny) into a "point image".
 *
 * Such a file holds `element vertex N` (x y z, float or double, plus any other scalar
 * properties) and `element range_grid C` (C = num_cols x num_rows cells, row-major, each a list
 * of 0 or 1 vertex index); `obj_info num_cols` and `obj_info num_rows` give the grid size.
 * vtkPLYReader reads only the vertices (the point cloud) and drops the grid; this reader keeps
 * the grid, so the scan can be meshed pixel by pixel (vtkImageDataToOBuffer does).
 *
 * Output: a vtkImageData of num_cols x num_rows x 1 pixels (extent [0, cols-1] x [0, rows-1] x
 * [0, 0], origin 0, spacing 1: pixel coordinates, not world coordinates). Grid cell
 * c = row * num_cols + col is pixel (i, j) = (col, row). Point data:
 * - "Points" (PointsArrayName()): vtkFloatArray, 3 components, the pixel's 3D point in world
 *   coordinates (after the pose, see below); NaN in all three components where the cell lists
 *   no vertex;
 * - "Valid" (ValidArrayName()): vtkUnsignedCharArray, 1 where the cell lists a vertex, else 0;
 *   the active scalars, so that a viewer shows the mask;
 * - every other scalar vertex property (e.g. "confidence", "intensity") as a vtkFloatArray of
 *   that name, NaN where empty.
 * Field data: "ScanToWorld" (vtkDoubleArray, 16 components, one tuple: the 4x4 pose applied,
 * row-major; the identity without a pose), "ScanName" (vtkStringArray, one value).
 *
 * Pose: with ConfFileName set, the reader looks up the line `bmesh <file> tx ty tz q0 q1 q2 q3`
 * of the scan (Stanford's .conf format; <file> is compared with ScanName, by default the base
 * name of FileName, with or without the ".ply" extension) and maps every point p to
 * world = R^T p + t, with R the rotation matrix of the unit quaternion (x, y, z, w) =
 * (q0, q1, q2, q3) (normalized first) and t = (tx, ty, tz). This is the convention that puts all
 * ten bunny scans onto the zippered reconstruction (Testing/Data/README.md). The pose is
 * applied in double precision and rounded to float, the precision of the file. Other lines of
 * the .conf file (`camera ...`, comments) are ignored. Without ConfFileName the points are
 * those of the file.
 *
 * The file must be binary little-endian PLY 1.0 ("format binary_little_endian 1.0"), with
 * "\n" (or "\r\n") header lines. The reader parses the header (elements in any order, any
 * number of other elements and properties, skipped by their declared types: char/int8,
 * uchar/uint8, short/int16, ushort/uint16, int/int32, uint/uint32, float/float32,
 * double/float64, and lists of them), checks every count against the bytes in the file before
 * it allocates anything, and refuses, with an error naming the problem and an empty output:
 * an ASCII or big-endian file (convert the original ASCII Stanford files with
 * Testing/Data/ascii_ply_to_binary.py), a missing or malformed header line, a missing vertex
 * or range_grid element, missing x/y/z or list properties, a grid size that is missing or
 * differs from the range_grid count, a cell listing more than one vertex, a vertex index out
 * of range, a truncated file or bytes after the last element, a file over 2 GiB, a conf file
 * without the scan or with a malformed bmesh line, and a non-finite pose.
 *
 * ParaView: a "sources" proxy ("Range Grid PLY Reader") with no ReaderFactory hint, since
 * ParaView's own PLY reader owns the .ply extension; open it from the Sources menu.
 */
#ifndef vtkRangeGridPLYReader_h
#define vtkRangeGridPLYReader_h

#include "vtkImageAlgorithm.h"
#include "vtkOBufferIOModule.h" // for export macro

#include <string> // for std::string

class VTKOBUFFERIO_EXPORT vtkRangeGridPLYReader : public vtkImageAlgorithm
{
public:
  static vtkRangeGridPLYReader* New();
  vtkTypeMacro(vtkRangeGridPLYReader, vtkImageAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// Names of the output arrays.
  static const char* PointsArrayName() { return "Points"; }
  static const char* ValidArrayName() { return "Valid"; }
  static const char* ScanToWorldArrayName() { return "ScanToWorld"; }
  static const char* ScanNameArrayName() { return "ScanName"; }
  ///@}

  ///@{
  /// The PLY file to read.
  vtkSetStringMacro(FileName);
  vtkGetStringMacro(FileName);
  ///@}

  ///@{
  /// Optional Stanford .conf file with the scans' poses (`bmesh` lines). Default: none.
  vtkSetStringMacro(ConfFileName);
  vtkGetStringMacro(ConfFileName);
  ///@}

  ///@{
  /// Name of the scan in the .conf file. Default (nullptr or empty): FileName's base name.
  vtkSetStringMacro(ScanName);
  vtkGetStringMacro(ScanName);
  ///@}

  /// 1 when the file is a binary little-endian PLY with vertex and range_grid elements.
  static int CanReadFile(const char* fileName);

  ///@{
  /// Results of the last read: pixels holding a point, and the pose applied (row-major).
  vtkGetMacro(NumberOfValidPixels, vtkIdType);
  vtkGetVectorMacro(ScanToWorld, double, 16);
  ///@}

  /// Why the last read failed ("" after a good read).
  const char* GetLastError() const { return this->LastError.c_str(); }

protected:
  vtkRangeGridPLYReader();
  ~vtkRangeGridPLYReader() override;

  int RequestInformation(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  /// Read the .conf pose of the scan into ScanToWorld; false (LastError set) on failure.
  bool ReadPose();

  char* FileName = nullptr;
  char* ConfFileName = nullptr;
  char* ScanName = nullptr;
  vtkIdType NumberOfValidPixels = 0;
  double ScanToWorld[16];
  std::string LastError;

private:
  vtkRangeGridPLYReader(const vtkRangeGridPLYReader&) = delete;
  void operator=(const vtkRangeGridPLYReader&) = delete;
};

#endif
