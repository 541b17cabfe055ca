// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkCoarsenOBuffer
 * @brief   A lower-resolution level of a hierarchical O-buffer (paper §5): the same samples
 *          gathered on a base grid whose cells are 2^Levels times larger.
 *
 * The coarse grid has the input's origin, its spacing times 2^Levels along the grid's axes,
 * and enough points to hold every input sample (coarse grid point I stands where input grid
 * point 2^Levels I is). Every input sample goes to the coarse grid point nearest to its
 * decoded position. The samples of one coarse cell, one source (the point array
 * SourceArrayName, "SourceId" as vtkMergeOBuffers writes it; all samples are one source
 * without it) and one sheet become one coarse sample:
 * - Position: for surface samples, those with unit normals (the active point normals, 3D
 *   grids) and no finite value in GradientMagnitudeArrayName, the point nearest to the
 *   samples' tangent planes, the quadric of §3.1 (Lindstrom 2000) over the samples instead of
 *   the triangles, minimized by pseudo-inverse about the samples' mean where the planes leave
 *   it free (a flat patch), or the sample nearest to that point where the planes do not meet
 *   (a fold); for volume samples (a CT's, whose normals are its gradients) and samples
 *   without normals, the mean. It is kept inside the coarse
 *   cell and quantized with the input's bits per axis, so it is not resampled onto the grid:
 *   this is the paper's point that a low-resolution O-buffer places its samples where the
 *   geometry is, unlike a downsampled regular grid.
 * - Sheets: samples whose normals face away from the cell's first sample's by more than 120
 *   degrees (both sides of a thin slab, a fold) are a second sheet with its own coarse sample,
 *   so two surfaces never collapse into one point between them.
 * - Attributes: every point array of the input (not the O-buffer's own structure arrays) is
 *   averaged over the samples, per component; integral types are rounded to the nearest
 *   value; the normals are averaged and normalized (NaN, a merged source without normals,
 *   stays NaN). A volume's scalars thus become the box filter of the 2^Levels-cubed voxels of
 *   a coarse cell, at their centroid.
 * The output is nonuniform where a coarse cell holds several sources or sheets, uniform
 * otherwise; it is never adaptive (an adaptive input's samples are taken at their decoded
 * positions). Samples are in the render form's order; the output is the same on any number of
 * threads. Field data that is not O-buffer structure (SourceNames, ...) is passed on.
 *
 * A volume's scalars averaged before they are classified lose a structure a few voxels thin
 * against the air around it (the mean falls under a transfer function's threshold). With
 * GenerateFineToCoarseMap, the filter also says which coarse sample each input sample went
 * into, so that vtkOBufferVolumeMapper's level of detail classifies the input's samples first
 * and combines their colours and opacities (classification before averaging). The filter is
 * public so that a pipeline can store or inspect the levels.
 */
#ifndef vtkCoarsenOBuffer_h
#define vtkCoarsenOBuffer_h

#include "vtkOBufferAlgorithm.h"
#include "vtkOBufferFiltersModule.h" // for export macro
#include "vtkSmartPointer.h"         // for the map

class vtkIdTypeArray;

class VTKOBUFFERFILTERS_EXPORT vtkCoarsenOBuffer : public vtkOBufferAlgorithm
{
public:
  static vtkCoarsenOBuffer* New();
  vtkTypeMacro(vtkCoarsenOBuffer, vtkOBufferAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// How many times the cells are halved: the coarse cells are 2^Levels input cells along each
  /// axis of the grid. 1..10, default 1.
  vtkSetClampMacro(Levels, int, 1, 10);
  vtkGetMacro(Levels, int);
  ///@}

  ///@{
  /// The point array whose finite values mark volume samples ("GradientMagnitude", as
  /// vtkImageDataToOBuffer writes it; vtkMergeOBuffers fills NaN for the other sources).
  vtkSetStringMacro(GradientMagnitudeArrayName);
  vtkGetStringMacro(GradientMagnitudeArrayName);
  ///@}

  ///@{
  /// The point array that keeps samples of different sources apart. Default "SourceId"; when
  /// the input has no such array every sample is one source.
  vtkSetStringMacro(SourceArrayName);
  vtkGetStringMacro(SourceArrayName);
  ///@}

  ///@{
  /// Whether RequestData keeps the map from input samples to output samples (8 bytes an input
  /// sample). Default off.
  vtkSetMacro(GenerateFineToCoarseMap, bool);
  vtkGetMacro(GenerateFineToCoarseMap, bool);
  vtkBooleanMacro(GenerateFineToCoarseMap, bool);
  ///@}

  /// With GenerateFineToCoarseMap, after an update: for each input sample (in the input's
  /// order), the output sample it went into; null otherwise.
  vtkIdTypeArray* GetFineToCoarseMap() { return this->FineToCoarseMap; }

protected:
  vtkCoarsenOBuffer();
  ~vtkCoarsenOBuffer() override;

  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  int Levels = 1;
  char* SourceArrayName = nullptr;
  char* GradientMagnitudeArrayName = nullptr;
  bool GenerateFineToCoarseMap = false;
  vtkSmartPointer<vtkIdTypeArray> FineToCoarseMap;

private:
  vtkCoarsenOBuffer(const vtkCoarsenOBuffer&) = delete;
  void operator=(const vtkCoarsenOBuffer&) = delete;
};

#endif
