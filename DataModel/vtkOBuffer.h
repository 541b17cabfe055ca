// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkOBuffer
 * @brief   An O-buffer (paper §2): samples stored as quantized offsets to the nearest point of a
 *          regular 2D or 3D base grid.
 *
 * The samples are the points of this vtkPolyData. Their positions are not stored: each sample
 * keeps the index of its grid point inside a brick (16^3 points in 3D, 64^2 in 2D) and its
 * quantized offset, and the points array (vtkOBufferPositionArray) decodes xyz on demand. The
 * samples are kept in the render form of §2.2: sorted by brick, by grid point inside the brick,
 * then by insertion order, so that the samples of one grid cell are contiguous and a brick is a
 * contiguous range. The cell -> first-sample table is two-level and sparse, as in the paper,
 * but per non-empty brick instead of per scanline, so memory follows the samples and never the
 * grid: a 1024^3 grid holding a surface costs what its samples cost. vtkOBufferBuilder is the
 * build form (cheap insertion and deletion) that produces it.
 *
 * Layout of the arrays (all ordinary VTK arrays, so ParaView's spreadsheet shows them and a
 * ShallowCopy into a plain vtkPolyData keeps them):
 * - point data "OBufferOffsets": Dimension components, vtkUnsignedCharArray (1..8 bits per
 *   axis), vtkUnsignedShortArray (9..16 bits) or vtkFloatArray (0 = float offsets, grid units);
 * - point data "OBufferLocalIndex": vtkUnsignedShortArray, index of the grid point in its brick;
 * - point data "OBufferLevels" (adaptive O-buffers only): vtkUnsignedCharArray, each sample's
 *   refinement level L; its offsets then have BitsPerAxis + L bits (OBufferGrid.h), and
 *   OBufferOffsets is a vtkUnsignedShortArray when some sample needs more than 8;
 * - field data "OBufferOrigin", "OBufferSpacing" (double[3]), "OBufferDimensions" (vtkTypeInt64
 *   [3]), "OBufferBitsPerAxis" (int[1]), "OBufferBrickKeys" (vtkTypeInt64 per non-empty brick,
 *   increasing), "OBufferBrickStarts" (vtkIdType, first sample of each brick, then the count).
 * Every other point-data array is a per-sample attribute (scalars, colours, normals, radius,
 * source id, ...).
 *
 * ParaView 5.11 delivers data to representations as the nearest VTK type, so O-buffer-aware
 * code receives a plain vtkPolyData that carries these arrays, and adopts it with Adopt() (or
 * vtkOBuffer::GetData(), which does so when needed). GetDataObjectType() is VTK_POLY_DATA for
 * the same reason: ParaView rejects type ids it does not know.
 *
 * Grid conventions and the quantization error bound are documented in OBufferGrid.h.
 */
#ifndef vtkOBuffer_h
#define vtkOBuffer_h

#include "vtkOBufferDataModelModule.h" // for export macro
#include "vtkPolyData.h"

#include <string>

class vtkIdTypeArray;
class vtkInformationVector;
class vtkTypeInt64Array;
class vtkUnsignedCharArray;
class vtkUnsignedShortArray;
namespace obuffer
{
struct Grid;
}

class VTKOBUFFERDATAMODEL_EXPORT vtkOBuffer : public vtkPolyData
{
public:
  static vtkOBuffer* New();
  vtkTypeMacro(vtkOBuffer, vtkPolyData);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// Names of the arrays that hold the O-buffer structure.
  static const char* OffsetsArrayName() { return "OBufferOffsets"; }
  static const char* LocalIndexArrayName() { return "OBufferLocalIndex"; }
  static const char* LevelsArrayName() { return "OBufferLevels"; }
  static const char* OriginArrayName() { return "OBufferOrigin"; }
  static const char* SpacingArrayName() { return "OBufferSpacing"; }
  static const char* DimensionsArrayName() { return "OBufferDimensions"; }
  static const char* BitsPerAxisArrayName() { return "OBufferBitsPerAxis"; }
  static const char* BrickKeysArrayName() { return "OBufferBrickKeys"; }
  static const char* BrickStartsArrayName() { return "OBufferBrickStarts"; }
  /// Whether a point array (offsets, local indices, levels) or a field array (the grid and
  /// brick tables) of this name is O-buffer structure rather than a per-sample attribute.
  static bool IsStructurePointArrayName(const char* name);
  static bool IsStructureFieldArrayName(const char* name);
  ///@}

  ///@{
  /// The base grid. Dimensions are grid points per axis (the z one is 1 in 2D).
  vtkGetVector3Macro(Origin, double);
  vtkGetVector3Macro(Spacing, double);
  vtkGetVector3Macro(Dimensions, int);
  /// 0 when offsets are floats, else 1..16.
  vtkGetMacro(BitsPerAxis, int);
  /// 2 (offset image) or 3 (offset volume).
  vtkGetMacro(Dimension, int);
  ///@}

  /// Samples are the points.
  vtkIdType GetNumberOfSamples() { return this->GetNumberOfPoints(); }

  ///@{
  /// Bricks: contiguous ranges of samples, one per non-empty brick of the base grid.
  vtkIdType GetNumberOfBricks();
  /// [first sample, one past the last sample] of a brick.
  void GetBrickSampleRange(vtkIdType brick, vtkIdType range[2]);
  /// Grid point of the brick's lowest corner.
  void GetBrickGridOrigin(vtkIdType brick, int ijk[3]);
  /// Grid points per brick edge: 16 in 3D, 64 in 2D.
  int GetBrickEdge();
  ///@}

  ///@{
  /// One sample: its grid point, its decoded offset (grid units), its world position.
  void GetSampleGridPoint(vtkIdType sample, int ijk[3]);
  void GetSampleOffset(vtkIdType sample, double offset[3]);
  void GetSamplePosition(vtkIdType sample, double x[3]);
  ///@}

  /**
   * The samples of grid point (cell) ijk: [first, one past the last]. Returns false (and an
   * empty range) when the cell holds no sample. O(log bricks + log samples-in-brick).
   */
  bool FindCellSamples(const int ijk[3], vtkIdType range[2]);

  ///@{
  /// The encoded arrays, for O-buffer-aware code that iterates them directly.
  vtkDataArray* GetOffsetsArray();
  vtkUnsignedShortArray* GetLocalIndexArray();
  vtkTypeInt64Array* GetBrickKeysArray();
  vtkIdTypeArray* GetBrickStartsArray();
  /// The levels of an adaptive O-buffer, or nullptr.
  vtkUnsignedCharArray* GetLevelsArray();
  ///@}

  /// An adaptive O-buffer: its samples carry refinement levels.
  bool IsAdaptive() { return this->GetLevelsArray() != nullptr; }

  /// The base grid as the plain C++ struct that the algorithms use.
  void GetGrid(obuffer::Grid& grid);

  /**
   * Check that a vtkPolyData carries a consistent O-buffer structure (see the class comment).
   * On failure, `why` (when given) says what is wrong. O(samples).
   */
  static bool HasOBufferStructure(vtkPolyData* data, std::string* why = nullptr);

  /**
   * Become a shallow copy of a vtkPolyData that carries an O-buffer structure (e.g. what
   * ParaView delivered), with positions decoded from it. Returns false, and leaves this object
   * empty, when the structure is missing or inconsistent; `why` says why.
   */
  bool Adopt(vtkPolyData* data, std::string* why = nullptr);

  /**
   * Set the whole structure at once (used by vtkOBufferBuilder and the reader): the arrays
   * become this O-buffer's arrays, the points decode from them. Attribute arrays already in
   * the point data are kept; the caller makes them as long as the sample count.
   */
  bool SetStructure(const obuffer::Grid& grid, vtkDataArray* offsets,
    vtkUnsignedShortArray* localIndex, vtkTypeInt64Array* brickKeys, vtkIdTypeArray* brickStarts,
    std::string* why = nullptr);

  ///@{
  /// Copies keep the structure; positions stay decoded on demand in both.
  void ShallowCopy(vtkDataObject* src) override;
  void DeepCopy(vtkDataObject* src) override;
  void Initialize() override;
  ///@}

  ///@{
  /// The O-buffer in an information object, or nullptr; a plain vtkPolyData carrying the
  /// structure is not one: algorithms Adopt() their input instead, which covers both.
  static vtkOBuffer* GetData(vtkInformation* info);
  static vtkOBuffer* GetData(vtkInformationVector* v, int i = 0);
  ///@}

protected:
  vtkOBuffer();
  ~vtkOBuffer() override;

  /// Refresh the cached grid and the decoding points from the arrays; false if inconsistent.
  bool UpdateFromArrays(std::string* why);
  void ClearGrid();

  double Origin[3];
  double Spacing[3];
  int Dimensions[3];
  int BitsPerAxis;
  int Dimension;

private:
  vtkOBuffer(const vtkOBuffer&) = delete;
  void operator=(const vtkOBuffer&) = delete;
};

#endif
