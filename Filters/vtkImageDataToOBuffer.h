// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkImageDataToOBuffer
 * @brief   Regular volumes (paper §3: "3D O-buffers with zero offsets") and depth images
 *          (paper §3: depth image -> triangle mesh -> O-buffer) to a 3D O-buffer.
 *
 * The input is one vtkImageData, or several (repeatable port 0) when they are all depth
 * images: the views of one scene, merged into one O-buffer in world coordinates.
 *
 * What an input is (InputType): AUTOMATIC (the default) takes an image with a single z slice
 * that carries a 3-component PointsArrayName array ("Points") or a camera (below) as a depth
 * image, and anything else as a volume. VOLUME and DEPTH_IMAGE force the choice.
 *
 * ## Volumes
 * Every voxel that can be seen becomes one sample, with every point-data array of the image as
 * its attributes (values copied, types kept; an unnamed scalar array is named "Scalars"), plus
 * - "Normals" (vtkFloatArray, 3 components): the unit vector -g/|g|, g the gradient of the
 *   selected scalar component by central differences in world units with vtkImageGradient's
 *   conventions (g_x = (s[i+1] - s[i-1]) / (2 h_x); on the image's boundary the missing
 *   neighbour is the voxel itself, as with HandleBoundaries on; a non-finite neighbour is
 *   treated the same way). Normals point from high to low values: out of dense structures
 *   (bone, skin) towards the air, like the outward normals of a polygonal surface, and like
 *   vtkFiniteDifferenceGradientEstimator, whose normals the volume ray casters shade with.
 *   Where g = 0 the normal is (0, 0, 0);
 * - "GradientMagnitude" (vtkFloatArray): |g|, scalar units per world unit.
 * The selected scalars are GetInputArrayToProcess(0) (default: the point scalars), component
 * ArrayComponent (default 0) of a multi-component array. Cell data is not used.
 *
 * Which voxels are kept ("memory follows content"): those whose value s passes both
 * - ScalarRange: min <= s <= max, when set (min <= max; the default (1, -1) means unset);
 * - OpacityFunction: OpacityFunction->GetValue(s) > 0, when set.
 * Non-finite values (NaN, +-inf) are never seen: they are dropped and counted
 * (GetNumberOfNonFiniteValues(), with a warning), not an error. GetNumberOfVoxels(),
 * GetNumberOfKeptSamples() report the result; a selection that keeps nothing gives an empty
 * O-buffer and a warning.
 *
 * The base grid: by default the image's own grid, grid point = voxel: origin = the position of
 * the voxel at the extent's lower corner, spacing = the image's spacing, dimensions = the
 * extent's. Offsets are then zero. With BitsPerAxis = b > 0 zero is not a quantization level
 * (levels are centred at (q + 1/2)/2^b - 1/2, OBufferGrid.h): it lies half way between levels
 * 2^(b-1) - 1 and 2^(b-1), and OBufferGrid.h's quantization (floor) stores the upper one, so a
 * voxel decodes 2^-(b+1) cells above its true position on each axis (0.00195 cells for b = 8):
 * exactly the documented bound, 2^-(b+1) per axis, sqrt(3)/2 2^-b in all. BitsPerAxis = 0
 * (float offsets) stores the zero exactly, at 12 instead of 3 bytes per sample. (An int16 CT
 * sample costs 23 bytes with 8 bits: offsets 3, brick index 2, value 2, normal 12, gradient
 * magnitude 4.)
 * Setting Resolution (> 0), Spacing or Bounds asks for another grid (the same properties as
 * vtkPolyDataToOBuffer): the input's bounds are the box of the voxels' cells (centres +- half
 * a spacing); Resolution cells along its longest axis, or Spacing, or the image's spacing when
 * only Bounds are given (so Bounds equal to that box give back the image's own grid). Each
 * voxel then becomes a sample at its own position on that grid, no resampling: with
 * Mode = NONUNIFORM every kept voxel is a sample (several per cell when the grid is coarser);
 * with UNIFORM one per cell, the kept voxel nearest the grid point by its decoded position
 * (ties: lowest voxel id).
 * ADAPTIVE is refused for volumes. Voxels outside explicit Bounds are dropped and counted
 * (GetNumberOfDroppedVoxels()). An image with a non-identity direction matrix is placed by
 * its physical positions (gradient rotated likewise); it needs a requested grid.
 *
 * ## Depth images
 * A 2D image (one z slice) whose pixels give 3D points becomes a triangle mesh, then samples
 * on it by vtkPolyDataToOBuffer with this filter's Resolution (0 means 256), Spacing,
 * Bounds, BitsPerAxis, Mode, MaximumError and MaximumLevel. A pixel's point is
 * - a "point image": the pixel's value in the 3-component PointsArrayName array (default
 *   "Points", world coordinates, any numeric type), e.g. vtkRangeGridPLYReader's output; empty
 *   where a component is not finite or the ValidArrayName array ("Valid") is 0;
 * - a depth image: d = the selected scalar component (as for volumes), the depth in world
 *   units along the camera's optical axis; empty where d is not finite or d <= 0. With pixel
 *   index (i, j) of the image's extent and the intrinsics (fx, fy, cx, cy) in pixels, the
 *   camera-frame point is ((i - cx) d / fx, (j - cy) d / fy, d) and the world point
 *   CameraToWorld * that. VTK's image readers put row 0 at the bottom (j up); for intrinsics
 *   of a v-down convention (OpenCV, Open3D, Kinect) use fy' = -fy and cy' = rows - 1 - cy.
 * The camera: the filter's CameraIntrinsics (fx, fy, cx, cy), when fx and fy are set (not
 * 0), with its CameraToWorld (row-major 4x4, default identity); otherwise the image's field
 * data: "CameraIntrinsics" (4 values fx, fy, cx, cy) and "CameraToWorld" (16 values,
 * row-major; identity when absent). A point image may carry a camera too (then it is used to
 * measure footprints and orient triangles, below).
 *
 * The mesh: every 2x2 pixel quad with four points gives two triangles, split along its
 * shorter 3D diagonal; a quad with three points gives one triangle. A triangle is dropped
 * (counted in GetNumberOfBrokenTriangles()) when one of its edges is longer than
 * DepthDiscontinuity (default 5) times the edge's pixel footprint, so no triangle spans a
 * depth jump (a silhouette). The footprint of an edge between pixels (du, dv) apart is
 * - with a camera: z sqrt((du / fx)^2 + (dv / fy)^2), z the nearer end's camera depth (the
 *   edge's length on a fronto-parallel plane at that depth);
 * - without (a point image): sqrt((du hx)^2 + (dv hy)^2), hx and hy the medians of the
 *   distances between horizontally and vertically adjacent points of the image (a scan's
 *   sample spacing; depth variation across the scan is ignored).
 * An edge k footprints long is a surface seen about acos(1/k) from head-on (5: 78 degrees).
 * Triangles face the camera (normal towards its centre) when there is one; otherwise they are
 * wound (i, j), (i+1, j), (i, j+1), normal along dP/di x dP/dj (towards the scanner for the
 * Stanford scans). The mesh's points are the pixels' points and carry the image's point
 * arrays (except PointsArrayName and ValidArrayName; with several inputs, the arrays all of
 * them have, plus "SourceId", the input's index), which the samples interpolate.
 * GetDepthMesh() is the mesh of the last run; GetNumberOfValidPixels(), GetNumberOfTriangles()
 * and GetNumberOfBrokenTriangles() count it.
 *
 * ## Errors (no output)
 * No input; an empty extent; a zero, negative or non-finite spacing; a non-finite origin; a
 * volume or depth image without scalars (or without an array of the requested component); a
 * scalar array shorter than the image; a NaN in ScalarRange; ADAPTIVE mode or several inputs
 * for a volume; DEPTH_IMAGE forced on a 3D image; a depth image without a camera; intrinsics
 * with fx or fy zero or not finite; a CameraToWorld that is not finite, not invertible or whose
 * last row is not (0, 0, 0, 1); a
 * direction matrix other than the identity without a requested grid; a depth image whose
 * mesh has no triangle; the grid errors of vtkPolyDataToOBuffer (OBufferGrid.h).
 *
 * Threads: vtkSMPTools; the output does not depend on the number of threads. Progress events
 * are sent between blocks of work, from the calling thread. The filter asks for the whole
 * extent of every input. In a parallel pipeline (several pieces), piece 0 converts the whole
 * input and the other pieces are empty, so no sample is duplicated (not yet a parallel
 * speed-up: that needs ghost voxels for the gradients and shared pixels for the meshes).
 */
#ifndef vtkImageDataToOBuffer_h
#define vtkImageDataToOBuffer_h

#include "vtkOBufferConversionFilter.h"
#include "vtkOBufferFiltersModule.h" // for export macro
#include "vtkSmartPointer.h"         // for vtkSmartPointer

#include <string> // for std::string

class vtkDataArray;
class vtkImageData;
class vtkOBuffer;
class vtkPiecewiseFunction;
class vtkPolyData;
namespace obuffer
{
struct Grid;
}

class VTKOBUFFERFILTERS_EXPORT vtkImageDataToOBuffer : public vtkOBufferConversionFilter
{
public:
  static vtkImageDataToOBuffer* New();
  vtkTypeMacro(vtkImageDataToOBuffer, vtkOBufferConversionFilter);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  enum InputTypes
  {
    AUTOMATIC = 0,
    VOLUME = 1,
    DEPTH_IMAGE = 2
  };

  ///@{
  /// Names of the arrays the filter adds to volume samples.
  static const char* NormalsArrayName() { return "Normals"; }
  static const char* GradientMagnitudeArrayName() { return "GradientMagnitude"; }
  ///@}

  ///@{
  /// What the input is: AUTOMATIC (default), VOLUME or DEPTH_IMAGE (see the class comment).
  vtkSetClampMacro(InputType, int, AUTOMATIC, DEPTH_IMAGE);
  vtkGetMacro(InputType, int);
  void SetInputTypeToAutomatic() { this->SetInputType(AUTOMATIC); }
  void SetInputTypeToVolume() { this->SetInputType(VOLUME); }
  void SetInputTypeToDepthImage() { this->SetInputType(DEPTH_IMAGE); }
  ///@}

  ///@{
  /**
   * Cells along the longest axis of the bounds. Default 0: for volumes the image's own grid
   * (unless Spacing or Bounds are set), for depth images 256.
   */
  vtkSetClampMacro(Resolution, int, 0, 1 << 30);
  vtkGetMacro(Resolution, int);
  ///@}

  // Spacing, Bounds and BitsPerAxis: vtkOBufferConversionFilter. Mode: adaptive for depth
  // images only; MaximumError and MaximumLevel: those of vtkPolyDataToOBuffer, for depth images.

  ///@{
  /// Component of the selected scalar array (volumes and depth images). Default 0.
  vtkSetClampMacro(ArrayComponent, int, 0, VTK_INT_MAX);
  vtkGetMacro(ArrayComponent, int);
  ///@}

  ///@{
  /// Volumes: keep voxels with min <= value <= max. Default (1, -1): unset (min > max).
  vtkSetVector2Macro(ScalarRange, double);
  vtkGetVector2Macro(ScalarRange, double);
  ///@}

  ///@{
  /// Volumes: keep voxels whose opacity is > 0. Default none (every voxel).
  virtual void SetOpacityFunction(vtkPiecewiseFunction* function);
  vtkGetObjectMacro(OpacityFunction, vtkPiecewiseFunction);
  ///@}

  ///@{
  /// Depth images: an edge longer than this many pixel footprints breaks the mesh. Default 5.
  vtkSetClampMacro(DepthDiscontinuity, double, 1.0, VTK_DOUBLE_MAX);
  vtkGetMacro(DepthDiscontinuity, double);
  ///@}

  ///@{
  /// Depth images: the camera's (fx, fy, cx, cy) in pixels. Default (0, 0, 0, 0): unset, the
  /// image's field data "CameraIntrinsics" is used.
  vtkSetVector4Macro(CameraIntrinsics, double);
  vtkGetVector4Macro(CameraIntrinsics, double);
  ///@}

  ///@{
  /// Depth images: camera-to-world 4x4, row-major, used with the filter's CameraIntrinsics.
  /// Default identity.
  vtkSetVectorMacro(CameraToWorld, double, 16);
  vtkGetVectorMacro(CameraToWorld, double, 16);
  ///@}

  ///@{
  /// Depth images: names of the per-pixel point array and of the validity mask.
  /// Defaults "Points" and "Valid" (what vtkRangeGridPLYReader writes).
  vtkSetStringMacro(PointsArrayName);
  vtkGetStringMacro(PointsArrayName);
  vtkSetStringMacro(ValidArrayName);
  vtkGetStringMacro(ValidArrayName);
  ///@}

  ///@{
  /// Results of the last run. Volumes: voxels in the input(s), samples kept, voxels dropped
  /// for a non-finite value or for lying outside an explicit grid.
  vtkGetMacro(NumberOfVoxels, vtkIdType);
  vtkGetMacro(NumberOfKeptSamples, vtkIdType);
  vtkGetMacro(NumberOfNonFiniteValues, vtkIdType);
  vtkGetMacro(NumberOfDroppedVoxels, vtkIdType);
  /// Depth images: pixels with a point, triangles kept, triangles dropped at discontinuities.
  vtkGetMacro(NumberOfValidPixels, vtkIdType);
  vtkGetMacro(NumberOfTriangles, vtkIdType);
  vtkGetMacro(NumberOfBrokenTriangles, vtkIdType);
  ///@}

  /// Depth images: the triangle mesh of the last run (empty after a volume).
  vtkPolyData* GetDepthMesh();

  /// Includes the opacity function's modification time.
  vtkMTimeType GetMTime() override;

protected:
  vtkImageDataToOBuffer();
  ~vtkImageDataToOBuffer() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestUpdateExtent(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  /// Checks shared by both kinds of input; "" or why not.
  std::string CheckImage(vtkImageData* image);
  bool IsDepthImage(vtkImageData* image);
  bool ConvertVolume(vtkImageData* image, vtkDataArray* scalars, vtkOBuffer* output);
  bool FitVolumeGrid(vtkImageData* image, bool& ownGrid, obuffer::Grid& grid);
  bool ConvertDepthImages(vtkInformationVector* inputs, vtkOBuffer* output);
  bool BuildDepthMesh(vtkImageData* image, int source, vtkPolyData* mesh);

  int InputType = AUTOMATIC;
  int Resolution = 0;
  int ArrayComponent = 0;
  double ScalarRange[2] = { 1.0, -1.0 };
  vtkPiecewiseFunction* OpacityFunction = nullptr;
  double DepthDiscontinuity = 5.0;
  double CameraIntrinsics[4] = { 0.0, 0.0, 0.0, 0.0 };
  double CameraToWorld[16];
  char* PointsArrayName = nullptr;
  char* ValidArrayName = nullptr;

  vtkIdType NumberOfVoxels = 0;
  vtkIdType NumberOfKeptSamples = 0;
  vtkIdType NumberOfNonFiniteValues = 0;
  vtkIdType NumberOfDroppedVoxels = 0;
  vtkIdType NumberOfValidPixels = 0;
  vtkIdType NumberOfTriangles = 0;
  vtkIdType NumberOfBrokenTriangles = 0;
  vtkSmartPointer<vtkPolyData> DepthMesh;

private:
  vtkImageDataToOBuffer(const vtkImageDataToOBuffer&) = delete;
  void operator=(const vtkImageDataToOBuffer&) = delete;
};

#endif
