// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkPolyDataToOBuffer
 * @brief   Point clouds (paper §3.2) to a 3D O-buffer.
 *
 * Every point of the input becomes a sample: its nearest grid point and its offset, quantized
 * with BitsPerAxis bits per axis (0 keeps float offsets). All point arrays are carried to the
 * samples. The base grid is either
 * - fitted: Resolution cells along the longest axis of Bounds (or of the input's bounds when
 *   Bounds are not set), cubic cells, the first grid point half a cell inside the minimum
 *   corner; or
 * - explicit: Spacing (all components > 0) over Bounds (or the input's bounds).
 * Points outside an explicit grid are dropped, with a warning that counts them.
 *
 * Modes:
 * - Uniform (default): one sample per grid cell, the input point nearest to the grid point
 *   (ties: the lowest point id), with that point's attributes;
 * - Nonuniform: every point is kept, several samples per cell where they fall together;
 * - Adaptive: not defined for point clouds; refused with an error.
 *
 * Input with non-finite coordinates, empty input, zero-extent bounds without an explicit
 * spacing, inverted bounds, and grids beyond 2^30 points per axis are errors: no output.
 */
#ifndef vtkPolyDataToOBuffer_h
#define vtkPolyDataToOBuffer_h

#include "vtkOBufferAlgorithm.h"
#include "vtkOBufferFiltersModule.h" // for export macro

class VTKOBUFFERFILTERS_EXPORT vtkPolyDataToOBuffer : public vtkOBufferAlgorithm
{
public:
  static vtkPolyDataToOBuffer* New();
  vtkTypeMacro(vtkPolyDataToOBuffer, vtkOBufferAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  enum Modes
  {
    UNIFORM = 0,
    NONUNIFORM = 1,
    ADAPTIVE = 2
  };

  ///@{
  /// Cells along the longest axis of the bounds, when Spacing is not set. Default 256.
  vtkSetClampMacro(Resolution, int, 1, 1 << 30);
  vtkGetMacro(Resolution, int);
  ///@}

  ///@{
  /// Explicit cell size, every component > 0. Default (0, 0, 0): unset, Resolution decides.
  /// Anything else (a zero, negative or non-finite component) is an error.
  vtkSetVector3Macro(Spacing, double);
  vtkGetVector3Macro(Spacing, double);
  ///@}

  ///@{
  /// Box the grid covers. Unset (every min > max, the default) means the input's bounds;
  /// inverted on one or two axes only is an error.
  vtkSetVector6Macro(Bounds, double);
  vtkGetVector6Macro(Bounds, double);
  ///@}

  ///@{
  /// Bits per axis of the quantized offsets: 0 (float offsets) or 1..16. Default 8.
  vtkSetClampMacro(BitsPerAxis, int, 0, 16);
  vtkGetMacro(BitsPerAxis, int);
  ///@}

  ///@{
  /// Uniform, nonuniform or adaptive O-buffer. Default uniform.
  vtkSetClampMacro(Mode, int, UNIFORM, ADAPTIVE);
  vtkGetMacro(Mode, int);
  void SetModeToUniform() { this->SetMode(UNIFORM); }
  void SetModeToNonuniform() { this->SetMode(NONUNIFORM); }
  void SetModeToAdaptive() { this->SetMode(ADAPTIVE); }
  ///@}

  ///@{
  /// Largest sample-to-surface distance, in grid units, that nonuniform and adaptive surface
  /// conversion accept before subdividing a cell. Default 0.05.
  vtkSetClampMacro(MaximumError, double, 0.0, 1.0);
  vtkGetMacro(MaximumError, double);
  ///@}

  ///@{
  /// Points dropped because they fell outside an explicit grid, in the last run.
  vtkGetMacro(NumberOfDroppedPoints, vtkIdType);
  ///@}

protected:
  vtkPolyDataToOBuffer();
  ~vtkPolyDataToOBuffer() override;

  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  int Resolution = 256;
  double Spacing[3] = { 0.0, 0.0, 0.0 };
  double Bounds[6] = { 1.0, -1.0, 1.0, -1.0, 1.0, -1.0 };
  int BitsPerAxis = 8;
  int Mode = UNIFORM;
  double MaximumError = 0.05;
  vtkIdType NumberOfDroppedPoints = 0;

private:
  vtkPolyDataToOBuffer(const vtkPolyDataToOBuffer&) = delete;
  void operator=(const vtkPolyDataToOBuffer&) = delete;
};

#endif
