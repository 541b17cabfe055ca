// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkOBufferVolumeMapper
 * @brief   Renders an O-buffer (a CT volume, surfaces, point clouds, or all of them merged) by
 *          object-order splatting in visibility order, on the CPU (paper §4, §7).
 *
 * Use it like any VTK volume mapper: a vtkVolume, a vtkVolumeProperty with colour and scalar
 * opacity transfer functions and shading. The input is a vtkOBuffer, or a vtkPolyData that
 * carries the O-buffer arrays (what ParaView delivers).
 *
 * Each sample is classified by its scalar (the input's active point scalars; 0 for every
 * sample when there are none, e.g. a surface converted without arrays) through the
 * transfer functions of its *component*: the value of the point array SourceArrayName
 * ("SourceId", written by vtkMergeOBuffers), 0 when there is none, up to 4 components
 * (vtkVolumeProperty's independent-component functions). So a CT and a surface merged into one
 * O-buffer keep their own colour, opacity and shading. A component marked as a surface
 * (SetSurfaceComponent) is drawn with disk footprints and its opacity taken as is; the others
 * are volumes: Gaussian footprints, opacity corrected for the cell size against the property's
 * scalar opacity unit distance, as ray casters do.
 *
 * The samples' places in 4096-entry tables over each component's scalar range (at the scalar
 * and, with a gradient, across the cell) are worked out once per input, and each brick's reach
 * in them, so an edit of the transfer functions reclassifies by table lookups only, and a
 * brick the new functions make transparent is left without looking at its samples (on the
 * whole 7 M-voxel cranium CT a frame after an edit costs about 15 % more than one without).
 *
 * Samples are composited front to back with "over" (blend mode composite). With blend mode
 * maximum intensity each pixel shows, through its component's colour and opacity functions,
 * the largest scalar of the volume cells its ray crosses (a ray caster's maximum intensity
 * projection with nearest-neighbour interpolation): opacity as given, no shading, surface
 * components not drawn, and always at the input's resolution (a coarse level's averages would
 * dim thin bright structures). The depth buffer of the opaque geometry drawn before is
 * respected (IntermixIntersectingGeometry), with parallel and perspective cameras, the camera
 * inside the volume included. The four switches below are
 * all on by default; each can be turned off to measure what it saves. The work is threaded with
 * vtkSMPTools; the image does not depend on the number of threads. The image goes to the
 * window as a premultiplied float texture over the rectangle the splats can have touched, each
 * pixel onto the pixel it was rendered and depth-tested for (OBufferImageDisplay.h), drawn
 * over what is there.
 *
 * The algorithm is described in OBufferSplatRenderer.h.
 */
#ifndef vtkOBufferVolumeMapper_h
#define vtkOBufferVolumeMapper_h

#include "vtkOBufferRenderingModule.h" // for export macro
#include "vtkVolumeMapper.h"

#include <cstdint>
#include <memory>

class vtkOBuffer;
class vtkVolumeProperty;
namespace obuffer
{
struct SplatCamera;
}

class VTKOBUFFERRENDERING_EXPORT vtkOBufferVolumeMapper : public vtkVolumeMapper
{
public:
  static vtkOBufferVolumeMapper* New();
  vtkTypeMacro(vtkOBufferVolumeMapper, vtkVolumeMapper);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// Warp samples incrementally with lookup tables over the quantized offsets (equations 1-2),
  /// instead of transforming each sample's decoded position. Default on.
  vtkSetMacro(UseLookupTableWarping, bool);
  vtkGetMacro(UseLookupTableWarping, bool);
  vtkBooleanMacro(UseLookupTableWarping, bool);
  ///@}

  ///@{
  /// Never visit bricks whose scalar range the transfer functions make fully transparent
  /// (maximum intensity: whose scalars lie where the opacity and all below it are zero, so
  /// that they can only leave a pixel transparent). Default on.
  vtkSetMacro(SkipTransparentBricks, bool);
  vtkGetMacro(SkipTransparentBricks, bool);
  vtkBooleanMacro(SkipTransparentBricks, bool);
  ///@}

  ///@{
  /// Cull bricks outside the view frustum. Default on.
  vtkSetMacro(CullOutsideFrustum, bool);
  vtkGetMacro(CullOutsideFrustum, bool);
  vtkBooleanMacro(CullOutsideFrustum, bool);
  ///@}

  ///@{
  /// Stop compositing where a pixel is opaque (maximum intensity: leave out a brick whose
  /// pixels all hold a larger scalar already; bricks go from the largest scalar down). Default
  /// on.
  vtkSetMacro(EarlyTermination, bool);
  vtkGetMacro(EarlyTermination, bool);
  vtkBooleanMacro(EarlyTermination, bool);
  ///@}

  ///@{
  /// Hide samples behind the opaque geometry already drawn (the depth buffer). Default on.
  vtkSetMacro(IntermixIntersectingGeometry, bool);
  vtkGetMacro(IntermixIntersectingGeometry, bool);
  vtkBooleanMacro(IntermixIntersectingGeometry, bool);
  ///@}

  ///@{
  /// The point array that says which component (transfer functions) a sample uses.
  /// Default "SourceId"; without that array every sample is component 0.
  vtkSetStringMacro(SourceArrayName);
  vtkGetStringMacro(SourceArrayName);
  ///@}

  ///@{
  /// The point array of scalar gradient magnitudes (per world unit) of volume samples
  /// ("GradientMagnitude", as vtkImageDataToOBuffer writes it). With it, a volume sample is
  /// classified by the transfer functions' average over the scalars across its cell instead of
  /// at its one value, which keeps sharp transfer functions from showing the slices. Empty or
  /// missing: point classification.
  vtkSetStringMacro(GradientMagnitudeArrayName);
  vtkGetStringMacro(GradientMagnitudeArrayName);
  ///@}

  ///@{
  /// Draw component c (0..3) as a surface: disk footprints, opacity as given; its samples
  /// without a finite scalar (a mesh merged next to a CT) use scalar 0. Default: none.
  void SetSurfaceComponent(int component, bool surface);
  bool GetSurfaceComponent(int component) const;
  ///@}

  ///@{
  /// Footprint size relative to the projected cell: the Gaussian of volume samples has
  /// sigma = 0.6 x VolumeFootprint x the grid spacing along each axis (default 0.75; its image
  /// is an ellipse where the cells are not cubes); surface disks have radius
  /// SurfaceFootprint cells (default 1: neighbouring samples of a surface can be two cells
  /// apart, and smaller disks leave holes between them).
  vtkSetClampMacro(VolumeFootprint, double, 0.25, 4.0);
  vtkGetMacro(VolumeFootprint, double);
  vtkSetClampMacro(SurfaceFootprint, double, 0.25, 4.0);
  vtkGetMacro(SurfaceFootprint, double);
  ///@}

  ///@{
  /**
   * Level of detail (paper §5): when the input's cells project to less than a pixel, render a
   * coarser level of the hierarchical O-buffer instead, the input coarsened by
   * vtkCoarsenOBuffer (cells 2^L times larger, samples placed by the quadric of the input's
   * samples, attributes averaged), built when a frame first needs it and kept until the input
   * changes. The level is the coarsest whose cells project to at most LevelOfDetailCellPixels
   * pixels (1..8) at the corner of the samples' bounds nearest to the eye, up to 4 levels; with
   * the eye inside the bounds, the input itself. The default, 2.5, coarsens once the finer
   * level's cells are under 1.25 pixels where they are largest: a surface then puts about two
   * samples or more on each pixel (more where it is seen at an angle), of which the pixel shows
   * the nearest, so the others cost time and add nothing. Set it to 1 to coarsen only below
   * half a pixel. A coarse level's volume samples are not classified by their averaged scalars
   * (a structure a few voxels thin, averaged with the air around it, would fall under the
   * transfer function's threshold): the input's samples are classified, and each coarse
   * sample takes their combined opacity (the same extinction spread over the coarse cell) and
   * their opacity-weighted colour and normal, again after each edit of the transfer
   * functions. Default on.
   */
  vtkSetMacro(LevelOfDetail, bool);
  vtkGetMacro(LevelOfDetail, bool);
  vtkBooleanMacro(LevelOfDetail, bool);
  vtkSetClampMacro(LevelOfDetailCellPixels, double, 1.0, 8.0);
  vtkGetMacro(LevelOfDetailCellPixels, double);
  ///@}

  ///@{
  /// What the last render did: the level of detail it rendered (0: the input), bricks in the
  /// O-buffer, skipped as transparent, culled, left out behind opaque pixels, brick rows left
  /// out (off their image strip or behind opaque pixels), samples warped and splatted, and how
  /// often a thread handed rows of its image strip to an idle one (to finish together). With
  /// more than one thread the counts vary a little from run to run, the image not: the bricks
  /// across rows handed over are warped by both threads.
  vtkGetMacro(LastLevel, int);
  vtkGetMacro(LastNumberOfBricks, vtkIdType);
  vtkGetMacro(LastBricksTransparent, vtkIdType);
  vtkGetMacro(LastBricksCulled, vtkIdType);
  vtkGetMacro(LastBricksOccluded, vtkIdType);
  vtkGetMacro(LastRowsSkipped, vtkIdType);
  vtkGetMacro(LastSamplesWarped, vtkIdType);
  vtkGetMacro(LastSamplesSplatted, vtkIdType);
  vtkGetMacro(LastStripHandovers, vtkIdType);
  /// Seconds the last frame spent splatting (the rest of Render: classification when the
  /// transfer functions changed, the depth-buffer read, drawing the image).
  vtkGetMacro(LastSplatTime, double);
  ///@}

  /// The premultiplied RGBA image of the last render (width x height x 4, bottom row first).
  const float* GetLastImage(int size[2]) const;

  ///@{
  /// The input: a vtkOBuffer, or a vtkPolyData carrying the O-buffer arrays (vtkVolumeMapper's
  /// own setter accepts only images).
  using Superclass::SetInputData;
  void SetInputData(vtkDataSet* input) override;
  ///@}

  void Render(vtkRenderer* renderer, vtkVolume* volume) override;
  void ReleaseGraphicsResources(vtkWindow* window) override;

protected:
  vtkOBufferVolumeMapper();
  ~vtkOBufferVolumeMapper() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;

  struct Level;
  /// Adopt the input as level 0 (dropping the coarser levels); false with an error if invalid.
  bool UpdateInput();
  /// The records and per-component scalar ranges of a level's samples.
  void PrepareLevel(Level& level);
  /// The level of detail for this view (building it when needed); sets LastLevel.
  Level& LevelFor(const obuffer::SplatCamera& view);
  /// Classify a level's samples and bricks for the volume's property, when it changed (or
  /// when the records of transparent bricks are wanted too, everyBrick, and were not). A
  /// coarse level's volume samples combine the classified samples of the input that went into
  /// them (classification before averaging).
  void Classify(Level& level, vtkVolumeProperty* property, bool everyBrick);
  static constexpr int MaximumLevelOfDetail = 4;

  bool UseLookupTableWarping = true;
  bool SkipTransparentBricks = true;
  bool CullOutsideFrustum = true;
  bool EarlyTermination = true;
  bool IntermixIntersectingGeometry = true;
  char* SourceArrayName = nullptr;
  char* GradientMagnitudeArrayName = nullptr;
  bool SurfaceComponent[4] = { false, false, false, false };
  double VolumeFootprint = 0.75;
  double SurfaceFootprint = 1.0;
  bool LevelOfDetail = true;
  double LevelOfDetailCellPixels = 2.5;

  int LastLevel = 0;
  vtkIdType LastNumberOfBricks = 0;
  vtkIdType LastBricksTransparent = 0;
  vtkIdType LastBricksCulled = 0;
  vtkIdType LastBricksOccluded = 0;
  vtkIdType LastRowsSkipped = 0;
  vtkIdType LastStripHandovers = 0;
  vtkIdType LastSamplesWarped = 0;
  vtkIdType LastSamplesSplatted = 0;
  double LastSplatTime = 0.0;

  struct Internals;
  std::unique_ptr<Internals> Internal;

private:
  vtkOBufferVolumeMapper(const vtkOBufferVolumeMapper&) = delete;
  void operator=(const vtkOBufferVolumeMapper&) = delete;
};

#endif
