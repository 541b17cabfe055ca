// SPDX-License-Identifier: BSD-3-Clause
#include "vtkOBufferSplatsRepresentation.h"

#include "vtkColorTransferFunction.h"
#include "vtkDataArray.h"
#include "vtkDiscretizableColorTransferFunction.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkMath.h"
#include "vtkMatrix4x4.h"
#include "vtkOBuffer.h"
#include "vtkOBufferSplatsVolume.h"
#include "vtkObjectFactory.h"
#include "vtkOutlineSource.h"
#include "vtkPVLODVolume.h"
#include "vtkPVRenderView.h"
#include "vtkPiecewiseFunction.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkPolyDataMapper.h"
#include "vtkRenderer.h"
#include "vtkSMPTools.h"
#include "vtkScalarsToColors.h"
#include "vtkVolumeProperty.h"

#include <algorithm>
#include <cmath>
#include <string>

vtkStandardNewMacro(vtkOBufferSplatsRepresentation);

namespace
{
constexpr int NumberOfComponents = 4; // vtkVolumeProperty's independent components
}

vtkOBufferSplatsRepresentation::vtkOBufferSplatsRepresentation()
{
  // A vtkPVLODVolume that stays out of dual depth peeling (see vtkOBufferSplatsVolume).
  this->Actor = vtkSmartPointer<vtkOBufferSplatsVolume>::New();
  this->Actor->SetProperty(this->Property);
  this->Mapper->SetInputData(this->RenderInput);
  this->Actor->SetMapper(this->Mapper);
  this->Actor->SetLODMapper(this->OutlineMapper);
  this->Actor->SetEnableLOD(1); // the outline until there is an O-buffer to draw
  this->SolidColor->AddRGBPoint(0.0, 1.0, 1.0, 1.0);
  this->SolidOpacity->AddPoint(0.0, 1.0);
  for (int c = 0; c < NumberOfComponents; ++c)
  {
    this->SolidProperty->SetColor(c, this->SolidColor);
    this->SolidProperty->SetScalarOpacity(c, this->SolidOpacity);
  }
}

vtkOBufferSplatsRepresentation::~vtkOBufferSplatsRepresentation() = default;

int vtkOBufferSplatsRepresentation::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkPolyData");
  info->Set(vtkAlgorithm::INPUT_IS_OPTIONAL(), 1);
  return 1;
}

int vtkOBufferSplatsRepresentation::RequestData(
  vtkInformation* request, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkMath::UninitializeBounds(this->DataBounds);
  this->DataSize = 0;
  this->Cache = nullptr;
  vtkPolyData* input = inputVector[0]->GetNumberOfInformationObjects() == 1
    ? vtkPolyData::GetData(inputVector[0], 0)
    : nullptr;
  if (input)
  {
    this->Cache = vtkSmartPointer<vtkPolyData>::New();
    this->Cache->ShallowCopy(input);
    std::string why;
    if (input->GetNumberOfPoints() > 0 && !vtkOBuffer::HasOBufferStructure(input, &why))
    {
      vtkErrorMacro("O-Buffer Splats draws O-buffers (the output of the O-buffer filters and "
                    "reader); this input is not one: "
        << why << ". Its outline is shown instead.");
    }
    if (input->GetNumberOfPoints() > 0)
    {
      this->Cache->GetBounds(this->DataBounds);
      this->OutlineSource->SetBounds(this->DataBounds);
      this->OutlineSource->Update();
    }
    this->DataSize = this->Cache->GetActualMemorySize();
  }
  return this->Superclass::RequestData(request, inputVector, outputVector);
}

int vtkOBufferSplatsRepresentation::ProcessViewRequest(
  vtkInformationRequestKey* requestType, vtkInformation* inInfo, vtkInformation* outInfo)
{
  if (!this->Superclass::ProcessViewRequest(requestType, inInfo, outInfo))
  {
    return 0;
  }
  if (requestType == vtkPVView::REQUEST_UPDATE())
  {
    // Piece 0: the O-buffer; piece 1: its outline, for ranks without the data.
    vtkPVRenderView::SetPiece(inInfo, this, this->Cache, this->DataSize, 0);
    vtkPVRenderView::SetPiece(inInfo, this, this->OutlineSource->GetOutputDataObject(0), 0, 1);
    outInfo->Set(vtkPVRenderView::NEED_ORDERED_COMPOSITING(), 1);
    vtkNew<vtkMatrix4x4> matrix;
    this->Actor->GetMatrix(matrix);
    vtkPVRenderView::SetGeometryBounds(inInfo, this, this->DataBounds, matrix);
    // Rendered where the data is; the brick tables must not be cut by a redistribution, so
    // the other data is sorted by these bounds (as image volumes are).
    vtkPVRenderView::SetRequiresDistributedRendering(inInfo, this, true);
    vtkPVRenderView::SetOrderedCompositingConfiguration(
      inInfo, this, vtkPVRenderView::USE_BOUNDS_FOR_REDISTRIBUTION);
  }
  else if (requestType == vtkPVView::REQUEST_UPDATE_LOD())
  {
    vtkPVRenderView::SetRequiresDistributedRenderingLOD(inInfo, this, true);
  }
  else if (requestType == vtkPVView::REQUEST_RENDER())
  {
    this->OutlineMapper->SetInputConnection(vtkPVRenderView::GetPieceProducer(inInfo, this, 1));
    this->UpdateMapperParameters(
      vtkPolyData::SafeDownCast(vtkPVView::GetDeliveredPiece(inInfo, this, 0)));
  }
  return 1;
}

bool vtkOBufferSplatsRepresentation::AddToView(vtkView* view)
{
  vtkPVRenderView* renderView = vtkPVRenderView::SafeDownCast(view);
  if (renderView)
  {
    renderView->GetRenderer()->AddActor(this->Actor);
    return this->Superclass::AddToView(view);
  }
  return false;
}

bool vtkOBufferSplatsRepresentation::RemoveFromView(vtkView* view)
{
  vtkPVRenderView* renderView = vtkPVRenderView::SafeDownCast(view);
  if (renderView)
  {
    renderView->GetRenderer()->RemoveActor(this->Actor);
    return this->Superclass::RemoveFromView(view);
  }
  return false;
}

bool vtkOBufferSplatsRepresentation::PrepareRenderInput(vtkPolyData* delivered)
{
  const char* name = nullptr;
  vtkInformation* info = this->GetInputArrayInformation(0);
  if (info && info->Has(vtkDataObject::FIELD_ASSOCIATION()) &&
    info->Has(vtkDataObject::FIELD_NAME()) &&
    info->Get(vtkDataObject::FIELD_ASSOCIATION()) == vtkDataObject::FIELD_ASSOCIATION_POINTS)
  {
    name = info->Get(vtkDataObject::FIELD_NAME()); // samples have no cells: points only
  }
  vtkDataArray* array = name && *name ? delivered->GetPointData()->GetArray(name) : nullptr;
  const bool solid = array == nullptr;
  int mode = -1, component = -1;
  if (array && array->GetNumberOfComponents() > 1)
  {
    // As the lookup table maps it: one component, or the magnitude.
    vtkColorTransferFunction* lut = this->LookupTable ? this->LookupTable.GetPointer()
                                                      : this->Property->GetRGBTransferFunction(0);
    mode = lut->GetVectorMode() == vtkScalarsToColors::COMPONENT ? vtkScalarsToColors::COMPONENT
                                                                 : vtkScalarsToColors::MAGNITUDE;
    component = mode == vtkScalarsToColors::COMPONENT
      ? std::max(0, std::min(array->GetNumberOfComponents() - 1, lut->GetVectorComponent()))
      : -1;
  }
  const std::string arrayName = solid ? std::string() : std::string(name);
  if (delivered == this->PreparedFrom && delivered->GetMTime() == this->PreparedTime &&
    arrayName == this->PreparedArray && mode == this->PreparedMode &&
    component == this->PreparedComponent)
  {
    return !this->PreparedSolid;
  }

  this->RenderInput->ShallowCopy(delivered); // own attributes, shared arrays
  vtkPointData* pd = this->RenderInput->GetPointData();
  if (solid)
  {
    // Any one-component array will do under constant transfer functions; every O-buffer has
    // this one.
    pd->SetActiveScalars(vtkOBuffer::LocalIndexArrayName());
  }
  else if (mode < 0)
  {
    pd->SetActiveScalars(arrayName.c_str());
  }
  else
  {
    const vtkIdType n = array->GetNumberOfTuples();
    vtkSmartPointer<vtkDataArray> reduced;
    if (array->GetDataType() == VTK_DOUBLE)
    {
      reduced = vtkSmartPointer<vtkDoubleArray>::New();
    }
    else
    {
      reduced = vtkSmartPointer<vtkFloatArray>::New();
    }
    const std::string reducedName = arrayName +
      (mode == vtkScalarsToColors::COMPONENT ? "_" + std::to_string(component) : "_Magnitude");
    reduced->SetName(reducedName.c_str());
    reduced->SetNumberOfTuples(n);
    const int nc = array->GetNumberOfComponents();
    vtkSMPTools::For(0, n, [&](vtkIdType begin, vtkIdType end) {
      for (vtkIdType i = begin; i < end; ++i)
      {
        double v = 0.0;
        if (component >= 0)
        {
          v = array->GetComponent(i, component);
        }
        else
        {
          for (int c = 0; c < nc; ++c)
          {
            const double x = array->GetComponent(i, c);
            v += x * x;
          }
          v = std::sqrt(v);
        }
        reduced->SetComponent(i, 0, v);
      }
    });
    pd->AddArray(reduced);
    pd->SetActiveScalars(reducedName.c_str());
  }
  this->PreparedFrom = delivered;
  this->PreparedTime = delivered->GetMTime();
  this->PreparedArray = arrayName;
  this->PreparedMode = mode;
  this->PreparedComponent = component;
  this->PreparedSolid = solid;
  return !solid;
}

void vtkOBufferSplatsRepresentation::ComputeSurfaceComponents(vtkPolyData* data, bool surface[4])
{
  for (int c = 0; c < NumberOfComponents; ++c)
  {
    surface[c] = this->AutomaticSurfaceComponents || this->SurfaceComponents[c];
  }
  if (!this->AutomaticSurfaceComponents || this->GradientMagnitudeArrayName.empty() ||
    !data->GetPointData()->GetArray(this->GradientMagnitudeArrayName.c_str()))
  {
    return; // explicit flags, or no volume samples at all
  }
  // Volume samples are present. A merge says which of its sources supplied the gradients.
  vtkDataArray* has =
    vtkDataArray::SafeDownCast(data->GetFieldData()->GetAbstractArray("SourceHasArray"));
  int k = -1;
  for (int j = 0; has && j < has->GetNumberOfComponents(); ++j)
  {
    const char* componentName = has->GetComponentName(j);
    if (componentName && this->GradientMagnitudeArrayName == componentName)
    {
      k = j;
    }
  }
  for (int c = 0; c < NumberOfComponents; ++c)
  {
    surface[c] = k >= 0 && (c >= has->GetNumberOfTuples() || has->GetComponent(c, k) == 0.0);
  }
}

bool vtkOBufferSplatsRepresentation::UpdateMapperParameters(vtkPolyData* delivered)
{
  this->NumberOfSamples = 0;
  if (!delivered || delivered->GetNumberOfPoints() == 0 ||
    !vtkOBuffer::HasOBufferStructure(delivered))
  {
    // Nothing to splat here: the outline (empty where there is no data at all).
    this->Actor->SetEnableLOD(1);
    this->PreparedFrom = nullptr;
    return false;
  }
  const bool solid = !this->PrepareRenderInput(delivered);
  vtkVolumeProperty* property =
    solid ? this->SolidProperty.GetPointer() : this->Property.GetPointer();
  if (!solid)
  {
    // One colour map for every component: ParaView edits one pair of transfer functions.
    vtkColorTransferFunction* color = this->GetEffectiveColor();
    vtkPiecewiseFunction* opacity = this->Property->GetScalarOpacity(0);
    for (int c = 0; c < NumberOfComponents; ++c)
    {
      if (this->Property->GetRGBTransferFunction(c) != color)
      {
        this->Property->SetColor(c, color);
      }
      if (this->Property->GetScalarOpacity(c) != opacity)
      {
        this->Property->SetScalarOpacity(c, opacity);
      }
    }
  }
  // Opacity per unit distance; by default per grid cell, the length the mapper corrects for.
  double unit = this->OpacityUnitDistance;
  if (!(unit > 0.0))
  {
    vtkDataArray* spacing = vtkDataArray::SafeDownCast(
      delivered->GetFieldData()->GetAbstractArray(vtkOBuffer::SpacingArrayName()));
    vtkDataArray* offsets = delivered->GetPointData()->GetArray(vtkOBuffer::OffsetsArrayName());
    const bool three = offsets && offsets->GetNumberOfComponents() == 3;
    unit = std::cbrt(spacing->GetComponent(0, 0) * spacing->GetComponent(0, 1) *
      (three ? spacing->GetComponent(0, 2) : 1.0));
  }
  for (int c = 0; c < NumberOfComponents; ++c)
  {
    property->SetShade(c, this->Shade ? 1 : 0);
    property->SetAmbient(c, this->Ambient);
    property->SetDiffuse(c, this->Diffuse);
    property->SetSpecular(c, this->Specular);
    property->SetSpecularPower(c, this->SpecularPower);
    property->SetScalarOpacityUnitDistance(c, unit);
  }
  if (this->Actor->GetProperty() != property)
  {
    this->Actor->SetProperty(property);
  }
  this->ComputeSurfaceComponents(delivered, this->UsedSurfaceComponents);
  for (int c = 0; c < NumberOfComponents; ++c)
  {
    this->Mapper->SetSurfaceComponent(c, this->UsedSurfaceComponents[c]);
  }
  this->Actor->SetEnableLOD(0);
  this->NumberOfSamples = delivered->GetNumberOfPoints();
  return true;
}

void vtkOBufferSplatsRepresentation::SetColor(vtkColorTransferFunction* lut)
{
  this->LookupTable = lut;
  this->Superclass::SetColor(lut);
}

vtkColorTransferFunction* vtkOBufferSplatsRepresentation::GetEffectiveColor()
{
  auto* discrete = vtkDiscretizableColorTransferFunction::SafeDownCast(this->LookupTable);
  if (!discrete || !discrete->GetDiscretize() || discrete->GetIndexedLookup())
  {
    return this->LookupTable ? this->LookupTable.GetPointer()
                             : this->Property->GetRGBTransferFunction(0);
  }
  if (discrete == this->DiscreteSource && discrete->GetMTime() <= this->DiscreteTime)
  {
    return this->DiscreteColor;
  }
  // A step function with the table's colours: constant over each of its bins (logarithmic
  // bins for a log scale), evaluated at the bin's centre by the table itself.
  discrete->Build();
  const double* range = discrete->GetRange();
  const vtkIdType n = std::max<vtkIdType>(1, discrete->GetNumberOfValues());
  const bool log = discrete->GetUseLogScale() != 0 && range[0] > 0.0 && range[1] > 0.0;
  const double l0 = log ? std::log10(range[0]) : 0.0, l1 = log ? std::log10(range[1]) : 0.0;
  auto edge = [&](double t) {
    return log ? std::pow(10.0, l0 + t * (l1 - l0)) : range[0] + t * (range[1] - range[0]);
  };
  this->DiscreteColor->RemoveAllPoints();
  this->DiscreteColor->SetColorSpaceToRGB();
  this->DiscreteColor->SetClamping(1);
  for (vtkIdType k = 0; k < n; ++k)
  {
    const double x0 = edge(static_cast<double>(k) / n);
    const double x1 = edge(static_cast<double>(k + 1) / n);
    double rgb[3];
    discrete->GetColor(edge((k + 0.5) / n), rgb);
    this->DiscreteColor->AddRGBPoint(x0, rgb[0], rgb[1], rgb[2]);
    const double end = k + 1 < n ? x1 - 1e-6 * (x1 - x0) : x1; // steps, not ramps
    this->DiscreteColor->AddRGBPoint(end, rgb[0], rgb[1], rgb[2]);
  }
  this->DiscreteSource = discrete;
  this->DiscreteTime = discrete->GetMTime();
  return this->DiscreteColor;
}

//------------------------------------------------------------------------------------------
// Forwarded to the mapper.

void vtkOBufferSplatsRepresentation::SetUseLookupTableWarping(bool value)
{
  this->Mapper->SetUseLookupTableWarping(value);
}

void vtkOBufferSplatsRepresentation::SetSkipTransparentBricks(bool value)
{
  this->Mapper->SetSkipTransparentBricks(value);
}

void vtkOBufferSplatsRepresentation::SetCullOutsideFrustum(bool value)
{
  this->Mapper->SetCullOutsideFrustum(value);
}

void vtkOBufferSplatsRepresentation::SetEarlyTermination(bool value)
{
  this->Mapper->SetEarlyTermination(value);
}

void vtkOBufferSplatsRepresentation::SetBlendMode(int mode)
{
  this->Mapper->SetBlendMode(mode);
}

void vtkOBufferSplatsRepresentation::SetIntermixIntersectingGeometry(bool value)
{
  this->Mapper->SetIntermixIntersectingGeometry(value);
}

void vtkOBufferSplatsRepresentation::SetVolumeFootprint(double value)
{
  this->Mapper->SetVolumeFootprint(value);
}

void vtkOBufferSplatsRepresentation::SetSurfaceFootprint(double value)
{
  this->Mapper->SetSurfaceFootprint(value);
}

void vtkOBufferSplatsRepresentation::SetLevelOfDetail(bool value)
{
  this->Mapper->SetLevelOfDetail(value);
}

void vtkOBufferSplatsRepresentation::SetLevelOfDetailCellPixels(double value)
{
  this->Mapper->SetLevelOfDetailCellPixels(value);
}

void vtkOBufferSplatsRepresentation::SetSourceArrayName(const char* name)
{
  this->Mapper->SetSourceArrayName(name);
}

void vtkOBufferSplatsRepresentation::SetGradientMagnitudeArrayName(const char* name)
{
  this->Mapper->SetGradientMagnitudeArrayName(name);
  this->GradientMagnitudeArrayName = name ? name : "";
}

//------------------------------------------------------------------------------------------
// Surface components, opacity, solid colour, shading.

void vtkOBufferSplatsRepresentation::SetAutomaticSurfaceComponents(bool value)
{
  if (this->AutomaticSurfaceComponents != value)
  {
    this->AutomaticSurfaceComponents = value;
    this->Modified();
  }
}

void vtkOBufferSplatsRepresentation::SetSurfaceComponents(int c0, int c1, int c2, int c3)
{
  const int values[4] = { c0, c1, c2, c3 };
  for (int c = 0; c < NumberOfComponents; ++c)
  {
    this->SurfaceComponents[c] = values[c] != 0;
  }
  this->Modified();
}

bool vtkOBufferSplatsRepresentation::GetUsedSurfaceComponent(int component)
{
  return component >= 0 && component < NumberOfComponents &&
    this->UsedSurfaceComponents[component];
}

void vtkOBufferSplatsRepresentation::SetOpacityUnitDistance(double distance)
{
  this->OpacityUnitDistance = distance;
  this->Modified();
}

void vtkOBufferSplatsRepresentation::SetDiffuseColor(double r, double g, double b)
{
  this->DiffuseColor[0] = r;
  this->DiffuseColor[1] = g;
  this->DiffuseColor[2] = b;
  this->SolidColor->RemoveAllPoints();
  this->SolidColor->AddRGBPoint(0.0, r, g, b);
}

void vtkOBufferSplatsRepresentation::SetOpacity(double opacity)
{
  this->Opacity = opacity;
  this->SolidOpacity->RemoveAllPoints();
  this->SolidOpacity->AddPoint(0.0, opacity);
}

void vtkOBufferSplatsRepresentation::SetShade(bool shade)
{
  this->Shade = shade;
}

void vtkOBufferSplatsRepresentation::SetAmbient(double value)
{
  this->Ambient = value;
}

void vtkOBufferSplatsRepresentation::SetDiffuse(double value)
{
  this->Diffuse = value;
}

void vtkOBufferSplatsRepresentation::SetSpecular(double value)
{
  this->Specular = value;
}

void vtkOBufferSplatsRepresentation::SetSpecularPower(double value)
{
  this->SpecularPower = value;
}

//------------------------------------------------------------------------------------------
// Statistics.

vtkIdType vtkOBufferSplatsRepresentation::GetNumberOfSamples()
{
  return this->NumberOfSamples;
}

vtkIdType vtkOBufferSplatsRepresentation::GetLastSamplesSplatted()
{
  return this->NumberOfSamples > 0 ? this->Mapper->GetLastSamplesSplatted() : 0;
}

vtkIdType vtkOBufferSplatsRepresentation::GetLastNumberOfBricks()
{
  return this->NumberOfSamples > 0 ? this->Mapper->GetLastNumberOfBricks() : 0;
}

vtkIdType vtkOBufferSplatsRepresentation::GetLastBricksTransparent()
{
  return this->NumberOfSamples > 0 ? this->Mapper->GetLastBricksTransparent() : 0;
}

vtkIdType vtkOBufferSplatsRepresentation::GetLastBricksCulled()
{
  return this->NumberOfSamples > 0 ? this->Mapper->GetLastBricksCulled() : 0;
}

int vtkOBufferSplatsRepresentation::GetLastRenderedInOverlay()
{
  auto* volume = vtkOBufferSplatsVolume::SafeDownCast(this->Actor);
  return volume && volume->GetLastRenderedInOverlay() ? 1 : 0;
}

void vtkOBufferSplatsRepresentation::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "DiffuseColor: " << this->DiffuseColor[0] << " " << this->DiffuseColor[1]
     << " " << this->DiffuseColor[2] << "\n";
  os << indent << "Opacity: " << this->Opacity << "\n";
  os << indent << "Shade: " << this->Shade << "\n";
  os << indent << "Ambient: " << this->Ambient << "\n";
  os << indent << "Diffuse: " << this->Diffuse << "\n";
  os << indent << "Specular: " << this->Specular << "\n";
  os << indent << "SpecularPower: " << this->SpecularPower << "\n";
  os << indent << "OpacityUnitDistance: " << this->OpacityUnitDistance << "\n";
  os << indent << "AutomaticSurfaceComponents: " << this->AutomaticSurfaceComponents << "\n";
  os << indent << "SurfaceComponents:";
  for (bool s : this->SurfaceComponents)
  {
    os << " " << s;
  }
  os << "\n" << indent << "NumberOfSamples: " << this->NumberOfSamples << "\n";
  os << indent << "Mapper:\n";
  this->Mapper->PrintSelf(os, indent.GetNextIndent());
}
