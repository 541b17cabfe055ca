// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkOBufferBuilder
 * @brief   The build form of an O-buffer (paper §2.2): cheap insertion and deletion of samples,
 *          then Finalize() into the compact, cache-ordered render form (vtkOBuffer).
 *
 * The paper keeps a grid of linked sample lists while building; appending samples in any order
 * and sorting once is cheaper and needs no memory per grid cell. Each sample keeps its sort key
 * (brick, point in brick) and its quantized offset from the moment it is inserted, so the error
 * bound of OBufferGrid.h holds for what Finalize() writes.
 *
 * Per-sample attributes go into GetSampleData() at the sample's id (InsertNextSample returns
 * it), or are set in bulk after SetNumberOfSamples(); Finalize() reorders them with the samples.
 *
 * When several samples fall into one grid cell, CellRule decides what is kept:
 * - KEEP_ALL: every sample (a nonuniform O-buffer);
 * - KEEP_NEAREST: the sample nearest to the grid point (ties: lowest id), a uniform O-buffer;
 * - KEEP_HIGHEST_PRIORITY: the sample whose value in the point-data array PriorityArrayName is
 *   largest, then the nearest, then the lowest id.
 * Whatever the rule and the number of threads, the result is the same.
 */
#ifndef vtkOBufferBuilder_h
#define vtkOBufferBuilder_h

#include "vtkObject.h"
#include "vtkOBufferDataModelModule.h" // for export macro
#include "vtkSmartPointer.h"

#include "OBufferBulkAllocator.h" // for the sample arrays

#include <cstdint>
#include <vector>

class vtkOBuffer;
class vtkPointData;
namespace obuffer
{
struct Grid;
}

class VTKOBUFFERDATAMODEL_EXPORT vtkOBufferBuilder : public vtkObject
{
public:
  static vtkOBufferBuilder* New();
  vtkTypeMacro(vtkOBufferBuilder, vtkObject);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  /**
   * Start a new O-buffer on this base grid (see OBufferGrid.h); drops the samples so far.
   * dimension is 2 or 3; bitsPerAxis 0 (float offsets) or 1..16. Returns false, with an error
   * message, for a grid that cannot be used.
   */
  bool SetGrid(const double origin[3], const double spacing[3], const int dimensions[3],
    int dimension, int bitsPerAxis);
#ifndef __VTK_WRAP__
  bool SetGrid(const obuffer::Grid& grid);
#endif

  ///@{
  /**
   * Append a sample at world position x, or at grid point ijk with an offset in grid units.
   * Returns its id, or -1 (and nothing appended) when it lies outside the grid or is not finite.
   */
  vtkIdType InsertNextSample(const double x[3]);
  vtkIdType InsertNextSample(const int ijk[3], const double offset[3]);
  ///@}

  ///@{
  /**
   * Bulk insertion: make room for n samples, then set them, from several threads at once if
   * wanted (each id from one thread). A sample that is not set, or is set outside the grid, is
   * dropped by Finalize(). SetSample returns false for such a position.
   */
  void SetNumberOfSamples(vtkIdType n);
  bool SetSample(vtkIdType id, const double x[3]);
#ifndef __VTK_WRAP__
  bool SetSample(vtkIdType id, const std::int64_t ijk[3], const double offset[3]);
  /// A sample of an adaptive O-buffer: `level` 0..MaximumLevel, its offset quantized with
  /// BitsPerAxis + level bits (OBufferGrid.h).
  bool SetSample(vtkIdType id, const std::int64_t ijk[3], const double offset[3], int level);
#endif
  ///@}

  /// Remove a sample; Finalize() skips it.
  void DeleteSample(vtkIdType id);

  /// Samples inserted so far, deleted ones included.
  vtkIdType GetNumberOfSamples() const { return static_cast<vtkIdType>(this->Keys.size()); }

  /// Per-sample attributes, indexed by sample id.
  vtkPointData* GetSampleData();

  enum CellRules
  {
    KEEP_ALL = 0,
    KEEP_NEAREST = 1,
    KEEP_HIGHEST_PRIORITY = 2
  };
  vtkSetClampMacro(CellRule, int, KEEP_ALL, KEEP_HIGHEST_PRIORITY);
  vtkGetMacro(CellRule, int);

  ///@{
  /// Build an adaptive O-buffer with sample levels up to this (1..8), or a plain one (0, the
  /// default). Set it after SetGrid and before inserting samples; adaptive O-buffers keep every
  /// sample (CellRule KEEP_ALL).
  void SetMaximumLevel(int level);
  vtkGetMacro(MaximumLevel, int);
  ///@}
  vtkSetStringMacro(PriorityArrayName);
  vtkGetStringMacro(PriorityArrayName);

  /**
   * Sort the samples into the render form and store them in `output`, with their attributes.
   * The builder is empty afterwards (its grid stays). Returns false, with an error message,
   * when the attributes do not match the samples or no grid was set.
   */
  bool Finalize(vtkOBuffer* output);

protected:
  vtkOBufferBuilder();
  ~vtkOBufferBuilder() override;

  void Reset();
  /// Resize the sample arrays, keeping what is there.
  void SetNumberOfSamplesKeeping(vtkIdType n);
  /// Keep the levels attribute (adaptive O-buffers) as long as the samples.
  void ResizeLevels(vtkIdType n);
#ifndef __VTK_WRAP__
  /// SetSample without the checks, for a grid point and offset known to be in range.
  void StoreSample(vtkIdType id, const std::int64_t ijk[3], const double offset[3], int level);
#endif

  obuffer::Grid* Grid; // owned; a pointer so that the wrapped header needs no OBufferGrid.h
  bool HasGrid = false;
  int CellRule = KEEP_ALL;
  int MaximumLevel = 0;
  char* PriorityArrayName = nullptr;

  // Filled by the threads after resizing (see OBufferBulkAllocator.h).
  obuffer::BulkVector<std::uint64_t> Keys;      // obuffer::InvalidKey: outside or deleted
  obuffer::BulkVector<std::uint16_t> Quantized; // Dimension per sample, when BitsPerAxis > 0
  obuffer::BulkVector<float> FloatOffsets;      // Dimension per sample, when BitsPerAxis == 0
  vtkSmartPointer<vtkPointData> SampleData;

private:
  vtkOBufferBuilder(const vtkOBufferBuilder&) = delete;
  void operator=(const vtkOBufferBuilder&) = delete;
};

#endif
