// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkOBufferSplatsRepresentation
 * @brief   ParaView representation "O-Buffer Splats": draws an O-buffer with
 *          vtkOBufferVolumeMapper.
 *
 * The representation behind the "O-Buffer Splats" entry of the Representation combo of
 * ParaView's GeometryRepresentation (plugin.xml); the default for the outputs of the O-buffer
 * filters and reader. Its input is what ParaView delivers for an O-buffer: a vtkPolyData that
 * carries the O-buffer arrays (vtkOBuffer::HasOBufferStructure).
 *
 * Modelled on ParaView's volume representations (vtkImageVolumeRepresentation): RequestData
 * caches a shallow copy of the input; REQUEST_UPDATE hands it to the view as piece 0 and its
 * outline as piece 1, asks for distributed (server-side) rendering and ordered compositing by
 * the data's bounds (an O-buffer's brick tables must not be redistributed); REQUEST_RENDER puts
 * the delivered O-buffer into the Actor, a vtkOBufferSplatsVolume (a vtkPVLODVolume) with
 * vtkOBufferVolumeMapper, whose image is composited in the volume pass (in the overlay step
 * when the view peels translucent geometry, see vtkOBufferSplatsVolume). Where no O-buffer is
 * present (a client or a render-only rank, or an input that is not an O-buffer) the outline is
 * drawn instead.
 *
 * Colouring, as in ParaView's volume representations: ColorArrayName (a point array),
 * LookupTable (SetColor) and ScalarOpacityFunction (SetScalarOpacity), the colour and opacity
 * transfer functions ParaView's colour map editor edits, set on every component (SourceId 0..3)
 * of the vtkVolumeProperty; a discretized lookup table (ParaView's default) as its discrete
 * colours, as surfaces and the colour legend show it. The mapper classifies by the active point
 * scalars, so the colour array is made the active scalars of a shallow copy of the delivered
 * data; a multi-component array is reduced to the lookup table's vector component or magnitude
 * first. Without a colour
 * array (Solid Color) every sample gets DiffuseColor and Opacity. ScalarOpacityUnitDistance 0
 * (the default) means one grid cell, i.e. volume samples keep the opacity function's value.
 * Shading: Shade with Ambient, Diffuse, Specular and SpecularPower (shared with the Surface
 * representation's lighting properties), the mapper's headlight, with the samples' "Normals".
 *
 * Surface components: with AutomaticSurfaceComponents (default on) a component is drawn as a
 * volume when its samples came from a volume, i.e. the O-buffer has the mapper's gradient
 * magnitude array and, for a merged O-buffer, the field array "SourceHasArray" says that the
 * component's source supplied it; every other component (meshes, point clouds, depth images)
 * is drawn as a surface. Otherwise SetSurfaceComponents decides.
 */
#ifndef vtkOBufferSplatsRepresentation_h
#define vtkOBufferSplatsRepresentation_h

#include "vtkOBufferParaViewRepresentationModule.h" // for export macro
#include "vtkVolumeRepresentation.h"

#include "vtkNew.h"                 // for vtkNew
#include "vtkOBufferVolumeMapper.h" // for GetMapper
#include "vtkSmartPointer.h"        // for vtkSmartPointer

#include <string> // for std::string

class vtkColorTransferFunction;
class vtkPiecewiseFunction;
class vtkPolyData;
class vtkPolyDataMapper;
class vtkVolumeProperty;

class VTKOBUFFERPARAVIEWREPRESENTATION_EXPORT vtkOBufferSplatsRepresentation
  : public vtkVolumeRepresentation
{
public:
  static vtkOBufferSplatsRepresentation* New();
  vtkTypeMacro(vtkOBufferSplatsRepresentation, vtkVolumeRepresentation);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  int ProcessViewRequest(vtkInformationRequestKey* requestType, vtkInformation* inInfo,
    vtkInformation* outInfo) override;

  ///@{
  /// Forwarded to vtkOBufferVolumeMapper (see there); all on by default.
  void SetUseLookupTableWarping(bool value);
  void SetSkipTransparentBricks(bool value);
  void SetCullOutsideFrustum(bool value);
  void SetEarlyTermination(bool value);
  /// vtkVolumeMapper::COMPOSITE_BLEND (0, default) or MAXIMUM_INTENSITY_BLEND (1).
  void SetBlendMode(int mode);
  void SetIntermixIntersectingGeometry(bool value);
  void SetVolumeFootprint(double value);
  void SetSurfaceFootprint(double value);
  void SetLevelOfDetail(bool value);
  void SetLevelOfDetailCellPixels(double value);
  void SetSourceArrayName(const char* name);
  void SetGradientMagnitudeArrayName(const char* name);
  ///@}

  ///@{
  /// Which components (SourceId 0..3) are surfaces: decided from the data (default), or by
  /// SetSurfaceComponents (1 = surface, 0 = volume).
  void SetAutomaticSurfaceComponents(bool value);
  void SetSurfaceComponents(int c0, int c1, int c2, int c3);
  /// The surface flags of the last render (what the mapper was given).
  bool GetUsedSurfaceComponent(int component);
  ///@}

  /// The colour transfer function (ParaView's LookupTable). A discretized one
  /// (vtkDiscretizableColorTransferFunction with Discretize on, ParaView's default) is given to
  /// the mapper as its discrete colours, the ones ParaView's surfaces and colour legend show.
  void SetColor(vtkColorTransferFunction* lut);

  ///@{
  /// Opacity per unit distance of volume samples (world units); 0 (default) = one grid cell.
  void SetOpacityUnitDistance(double distance);
  ///@}

  ///@{
  /// Solid colour and opacity when no colour array is chosen.
  void SetDiffuseColor(double r, double g, double b);
  void SetOpacity(double opacity);
  ///@}

  ///@{
  /// Shading of every component by the headlight, from the samples' normals.
  void SetShade(bool shade);
  void SetAmbient(double value);
  void SetDiffuse(double value);
  void SetSpecular(double value);
  void SetSpecularPower(double value);
  ///@}

  ///@{
  /// What the mapper did in the last render (vtkOBufferVolumeMapper's statistics) and the
  /// samples it was given; 0 before the first render and where no O-buffer is present.
  vtkIdType GetNumberOfSamples();
  vtkIdType GetLastSamplesSplatted();
  vtkIdType GetLastNumberOfBricks();
  vtkIdType GetLastBricksTransparent();
  vtkIdType GetLastBricksCulled();
  /// 1 when the last frame drew the splats in the overlay step (inside depth peeling).
  int GetLastRenderedInOverlay();
  ///@}

  /// The mapper, for tests and other code built with the plugin.
  vtkOBufferVolumeMapper* GetMapper() { return this->Mapper; }

protected:
  vtkOBufferSplatsRepresentation();
  ~vtkOBufferSplatsRepresentation() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestData(vtkInformation* request, vtkInformationVector** inputVector,
    vtkInformationVector* outputVector) override;
  bool AddToView(vtkView* view) override;
  bool RemoveFromView(vtkView* view) override;

  /// Set up the mapper's input (scalars) and the volume's property for the delivered data;
  /// false when there is no O-buffer to draw.
  bool UpdateMapperParameters(vtkPolyData* delivered);
  /// Make the colour array the active scalars of this->RenderInput; false: Solid Color.
  bool PrepareRenderInput(vtkPolyData* delivered);
  /// The surface flags for `data` (automatic rule or the explicit ones).
  void ComputeSurfaceComponents(vtkPolyData* data, bool surface[4]);

  vtkNew<vtkOBufferVolumeMapper> Mapper;
  vtkNew<vtkPolyDataMapper> OutlineMapper;
  vtkSmartPointer<vtkPolyData> Cache;
  vtkNew<vtkPolyData> RenderInput;

  // What RenderInput was made from.
  vtkPolyData* PreparedFrom = nullptr;
  vtkMTimeType PreparedTime = 0;
  std::string PreparedArray;
  int PreparedMode = -1;
  int PreparedComponent = -1;
  bool PreparedSolid = true;

  /// The colour transfer function for the mapper: the lookup table, or its discrete colours.
  vtkColorTransferFunction* GetEffectiveColor();

  vtkSmartPointer<vtkColorTransferFunction> LookupTable;
  vtkNew<vtkColorTransferFunction> DiscreteColor; // steps at the lookup table's bins
  vtkColorTransferFunction* DiscreteSource = nullptr;
  vtkMTimeType DiscreteTime = 0;

  // Solid Color: constant transfer functions.
  vtkNew<vtkVolumeProperty> SolidProperty;
  vtkNew<vtkColorTransferFunction> SolidColor;
  vtkNew<vtkPiecewiseFunction> SolidOpacity;
  double DiffuseColor[3] = { 1.0, 1.0, 1.0 };
  double Opacity = 1.0;

  bool Shade = true;
  double Ambient = 0.0;
  double Diffuse = 1.0;
  double Specular = 0.0;
  double SpecularPower = 100.0;
  double OpacityUnitDistance = 0.0;

  bool AutomaticSurfaceComponents = true;
  bool SurfaceComponents[4] = { true, true, true, true };
  bool UsedSurfaceComponents[4] = { false, false, false, false };
  std::string GradientMagnitudeArrayName = "GradientMagnitude";

  vtkIdType NumberOfSamples = 0;

private:
  vtkOBufferSplatsRepresentation(const vtkOBufferSplatsRepresentation&) = delete;
  void operator=(const vtkOBufferSplatsRepresentation&) = delete;
};

#endif
