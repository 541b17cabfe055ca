// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkOBufferConversionFilter
 * @brief   Superclass of the filters that convert data into a 3D O-buffer: the base grid and
 *          refinement properties they share.
 *
 * The base grid is fitted (the subclass's resolution over Bounds, cubic cells) or explicit
 * (Spacing over Bounds); Bounds unset means the input's bounds. Offsets are quantized with
 * BitsPerAxis bits per axis (0 keeps float offsets). Mode chooses a uniform (one sample per
 * cell), nonuniform (several where needed) or adaptive (octree levels) O-buffer; MaximumError
 * and MaximumLevel bound the refinement of the nonuniform and adaptive modes. What each mode
 * means for a given input, and the resolution and its default, are the subclass's.
 */
#ifndef vtkOBufferConversionFilter_h
#define vtkOBufferConversionFilter_h

#include "vtkOBufferAlgorithm.h"
#include "vtkOBufferFiltersModule.h" // for export macro

class VTKOBUFFERFILTERS_EXPORT vtkOBufferConversionFilter : public vtkOBufferAlgorithm
{
public:
  vtkTypeMacro(vtkOBufferConversionFilter, vtkOBufferAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  enum Modes
  {
    UNIFORM = 0,
    NONUNIFORM = 1,
    ADAPTIVE = 2
  };

  ///@{
  /// Explicit cell size, every component > 0. Default (0, 0, 0): unset, the resolution
  /// decides. Anything else (a zero, negative or non-finite component) is an error.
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
  /// Largest sample-to-surface distance, in grid units, that the nonuniform and adaptive
  /// modes accept before subdividing a cell. Default 0.05.
  vtkSetClampMacro(MaximumError, double, 0.0, 1.0);
  vtkGetMacro(MaximumError, double);
  ///@}

  ///@{
  /// Subdivision depth limit of the nonuniform and adaptive modes (a subcell of level L is
  /// 2^-L cells wide). Default 3.
  vtkSetClampMacro(MaximumLevel, int, 0, 8);
  vtkGetMacro(MaximumLevel, int);
  ///@}

protected:
  vtkOBufferConversionFilter();
  ~vtkOBufferConversionFilter() override;

  double Spacing[3] = { 0.0, 0.0, 0.0 };
  double Bounds[6] = { 1.0, -1.0, 1.0, -1.0, 1.0, -1.0 };
  int BitsPerAxis = 8;
  int Mode = UNIFORM;
  double MaximumError = 0.05;
  int MaximumLevel = 3;

private:
  vtkOBufferConversionFilter(const vtkOBufferConversionFilter&) = delete;
  void operator=(const vtkOBufferConversionFilter&) = delete;
};

#endif
