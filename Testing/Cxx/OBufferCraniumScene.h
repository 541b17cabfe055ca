// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file   OBufferCraniumScene.h
 * @brief  The hybrid scene the splat mapper's reference tests and the rendering benchmark
 *         share: the cranium CT of Testing/Data/ct, its bone and skin surfaces, the transfer
 *         functions they are drawn with, and the renderers the splats are compared with
 *         (VTK's ray casters and polygon actors) set up the same way in both. Needs
 *         OBUFFER_DATA_DIR.
 */
#ifndef OBufferCraniumScene_h
#define OBufferCraniumScene_h

#include "vtkActor.h"
#include "vtkColorTransferFunction.h"
#include "vtkFixedPointVolumeRayCastMapper.h"
#include "vtkGPUVolumeRayCastMapper.h"
#include "vtkImageData.h"
#include "vtkMetaImageReader.h"
#include "vtkNew.h"
#include "vtkOBufferVolumeMapper.h"
#include "vtkPiecewiseFunction.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkPolyDataMapper.h"
#include "vtkProperty.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkSmartPointer.h"
#include "vtkTransform.h"
#include "vtkTransformPolyDataFilter.h"
#include "vtkTriangleFilter.h"
#include "vtkUnsignedCharArray.h"
#include "vtkVolume.h"
#include "vtkVolumeProperty.h"
#include "vtkWindowToImageFilter.h"
#include "vtkXMLPolyDataReader.h"

#include <cmath>
#include <initializer_list>
#include <string>

namespace obuffer_scene
{
/// The cranium CT: 256 x 256 x 108 int16 Hounsfield units.
inline vtkSmartPointer<vtkImageData> Cranium()
{
  vtkNew<vtkMetaImageReader> reader;
  reader->SetFileName(OBUFFER_DATA_DIR "/ct/cranium_ct0051_256x256x108_int16.mhd");
  reader->Update();
  return reader->GetOutput();
}

/// One of its iso-surfaces ("bone" or "skin") as triangles in the CT's world coordinates (the
/// files have y negated, Testing/Data/README.md).
inline vtkSmartPointer<vtkPolyData> CraniumSurface(const std::string& name)
{
  vtkNew<vtkXMLPolyDataReader> reader;
  reader->SetFileName(
    (std::string(OBUFFER_DATA_DIR) + "/ct/cranium_ct0051_" + name + "_surface.vtp").c_str());
  vtkNew<vtkTransform> flip;
  flip->Scale(1, -1, 1);
  vtkNew<vtkTransformPolyDataFilter> transform;
  transform->SetInputConnection(reader->GetOutputPort());
  transform->SetTransform(flip);
  vtkNew<vtkTriangleFilter> triangles;
  triangles->SetInputConnection(transform->GetOutputPort());
  triangles->Update();
  return triangles->GetOutput();
}

/// The CT's transfer functions on `component`: soft tissue faint and warm, bone bright;
/// linear interpolation (what the ray casters of the references do).
inline void CtFunctions(vtkVolumeProperty* property, int component)
{
  vtkNew<vtkColorTransferFunction> color;
  color->AddRGBPoint(-300, 0.6, 0.3, 0.2);
  color->AddRGBPoint(200, 0.9, 0.6, 0.5);
  color->AddRGBPoint(600, 1.0, 1.0, 0.9);
  color->AddRGBPoint(2000, 1, 1, 1);
  vtkNew<vtkPiecewiseFunction> opacity;
  opacity->AddPoint(-300, 0.0);
  opacity->AddPoint(-100, 0.02);
  opacity->AddPoint(200, 0.05);
  opacity->AddPoint(400, 0.6);
  opacity->AddPoint(2000, 0.9);
  property->SetColor(component, color);
  property->SetScalarOpacity(component, opacity);
  property->SetInterpolationTypeToLinear();
}

/// Functions for a maximum intensity projection of the CT: a grey ramp over its values,
/// opacity 0 below -200 HU rising to 1 at 1500 (bone).
inline void MipFunctions(vtkVolumeProperty* property)
{
  vtkNew<vtkColorTransferFunction> grey;
  grey->AddRGBPoint(-1000, 0, 0, 0);
  grey->AddRGBPoint(2000, 1, 1, 1);
  vtkNew<vtkPiecewiseFunction> ramp;
  ramp->AddPoint(-200, 0.0);
  ramp->AddPoint(1500, 1.0);
  property->SetColor(grey);
  property->SetScalarOpacity(ramp);
  property->SetInterpolationTypeToLinear();
}

/// A surface component: one colour and one opacity for every scalar.
inline void SurfaceFunctions(
  vtkVolumeProperty* property, int component, double r, double g, double b, double alpha)
{
  vtkNew<vtkColorTransferFunction> color;
  color->AddRGBPoint(-1e6, r, g, b);
  color->AddRGBPoint(1e6, r, g, b);
  vtkNew<vtkPiecewiseFunction> opacity;
  opacity->AddPoint(-1e6, alpha);
  opacity->AddPoint(1e6, alpha);
  property->SetColor(component, color);
  property->SetScalarOpacity(component, opacity);
}

/// A volume drawn by `mapper` with `property` in `renderer`.
inline void AddVolume(
  vtkRenderer* renderer, vtkAbstractVolumeMapper* mapper, vtkVolumeProperty* property)
{
  vtkNew<vtkVolume> volume;
  volume->SetMapper(mapper);
  volume->SetProperty(property);
  renderer->AddVolume(volume);
}

/// VTK's CPU ray caster on `image` at a fixed sample distance (no interactive adjustment).
inline void AddFixedPoint(vtkRenderer* renderer, vtkImageData* image, vtkVolumeProperty* property,
  double sampleDistance, int blendMode = vtkVolumeMapper::COMPOSITE_BLEND)
{
  vtkNew<vtkFixedPointVolumeRayCastMapper> mapper;
  mapper->SetInputData(image);
  mapper->AutoAdjustSampleDistancesOff();
  mapper->SetSampleDistance(sampleDistance);
  mapper->SetBlendMode(blendMode);
  AddVolume(renderer, mapper, property);
}

/// VTK's GPU ray caster on `image`; sampleDistance 0 keeps its default (automatic).
inline void AddGpuRayCaster(vtkRenderer* renderer, vtkImageData* image, vtkVolumeProperty* property,
  double sampleDistance, int blendMode = vtkVolumeMapper::COMPOSITE_BLEND)
{
  vtkNew<vtkGPUVolumeRayCastMapper> mapper;
  mapper->SetInputData(image);
  mapper->SetBlendMode(blendMode);
  if (sampleDistance > 0.0)
  {
    mapper->AutoAdjustSampleDistancesOff();
    mapper->SetSampleDistance(sampleDistance);
  }
  AddVolume(renderer, mapper, property);
}

/// What VTK needs for translucent geometry inside a volume: dual depth peeling for volumes.
inline void UseDualDepthPeeling(vtkRenderer* renderer, vtkRenderWindow* window)
{
  renderer->SetUseDepthPeeling(1);
  renderer->SetUseDepthPeelingForVolumes(true);
  renderer->SetMaximumNumberOfPeels(20);
  renderer->SetOcclusionRatio(0.0);
  window->SetAlphaBitPlanes(1);
}

/// A polygonal actor in one colour; `unlit` draws it flat (ambient only), as the unshaded
/// surface components of the splats are.
inline void AddActor(vtkRenderer* renderer, vtkPolyData* surface, double r, double g, double b,
  double opacity, bool unlit)
{
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(surface);
  mapper->ScalarVisibilityOff();
  vtkNew<vtkActor> actor;
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(r, g, b);
  actor->GetProperty()->SetOpacity(opacity);
  if (unlit)
  {
    actor->GetProperty()->SetAmbient(1.0);
    actor->GetProperty()->SetDiffuse(0.0);
  }
  renderer->AddActor(actor);
}

/// vtkOBufferVolumeMapper on `input`, the listed components drawn as surfaces.
inline vtkSmartPointer<vtkOBufferVolumeMapper> AddSplats(vtkRenderer* renderer, vtkDataSet* input,
  vtkVolumeProperty* property, std::initializer_list<int> surfaces)
{
  auto mapper = vtkSmartPointer<vtkOBufferVolumeMapper>::New();
  mapper->SetInputData(input);
  for (int component : surfaces)
  {
    mapper->SetSurfaceComponent(component, true);
  }
  AddVolume(renderer, mapper, property);
  return mapper;
}

/// The window's last frame (back buffer, not rendered again), RGB.
inline vtkSmartPointer<vtkUnsignedCharArray> Pixels(vtkRenderWindow* window)
{
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(window);
  grab->ReadFrontBufferOff();
  grab->ShouldRerenderOff();
  grab->Update();
  auto pixels = vtkSmartPointer<vtkUnsignedCharArray>::New();
  pixels->DeepCopy(grab->GetOutput()->GetPointData()->GetScalars());
  return pixels;
}

/// Peak signal-to-noise ratio of two images of 8-bit channels, in dB (200 when equal).
inline double Psnr(vtkUnsignedCharArray* a, vtkUnsignedCharArray* b)
{
  double mse = 0.0;
  const vtkIdType n = a->GetNumberOfValues();
  for (vtkIdType i = 0; i < n; ++i)
  {
    const double d = double(a->GetValue(i)) - double(b->GetValue(i));
    mse += d * d;
  }
  mse /= n;
  return mse > 0 ? 10.0 * std::log10(255.0 * 255.0 / mse) : 200.0;
}
} // namespace obuffer_scene

#endif
