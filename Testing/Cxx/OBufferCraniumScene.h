// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file   OBufferCraniumScene.h
 * @brief  The hybrid scene the splat mapper's reference tests and the rendering benchmark
 *         share: the cranium CT of Testing/Data/ct, its bone and skin surfaces, and the
 *         transfer functions they are drawn with. Needs OBUFFER_DATA_DIR.
 */
#ifndef OBufferCraniumScene_h
#define OBufferCraniumScene_h

#include "vtkColorTransferFunction.h"
#include "vtkImageData.h"
#include "vtkMetaImageReader.h"
#include "vtkNew.h"
#include "vtkPiecewiseFunction.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"
#include "vtkTransform.h"
#include "vtkTransformPolyDataFilter.h"
#include "vtkTriangleFilter.h"
#include "vtkVolumeProperty.h"
#include "vtkXMLPolyDataReader.h"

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
} // namespace obuffer_scene

#endif
