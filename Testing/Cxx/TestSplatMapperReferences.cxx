// SPDX-License-Identifier: BSD-3-Clause
// vtkOBufferVolumeMapper against independent VTK renderings of the same scene, in the same test,
// plus a baseline image of each of ours:
//  (a) a real CT alone, against vtkFixedPointVolumeRayCastMapper with the same transfer functions;
//  (b) the CT with an opaque surface through it, against FixedPoint plus a vtkPolyDataMapper actor;
//  (c) the CT with a translucent surface inside it (merged into the O-buffer), against
//      vtkGPUVolumeRayCastMapper with dual depth peeling for volumes;
//  (d) the cranium CT with its own bone (opaque) and skin (translucent) surfaces merged, the
//      hybrid scene of the demo, against the GPU ray caster with the surfaces as actors;
//  (e) the CT by maximum intensity projection, against FixedPoint's.
// PSNR thresholds are stated per case; the baselines use VTK 9.1's image difference at 10.
#include "vtkCamera.h"
#include "vtkImageData.h"
#include "vtkMergeOBuffers.h"
#include "vtkNew.h"
#include "vtkOBuffer.h"
#include "vtkImageDataToOBuffer.h"
#include "vtkPNGWriter.h"
#include "vtkPiecewiseFunction.h"
#include "vtkPointData.h"
#include "vtkPolyDataToOBuffer.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkSmartPointer.h"
#include "vtkSphereSource.h"
#include "vtkTesting.h"
#include "vtkTriangleFilter.h"
#include "vtkUnsignedCharArray.h"
#include "vtkVolumeProperty.h"

#include "OBufferCraniumScene.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace
{
constexpr int Size = 512;

using namespace obuffer_scene;

vtkSmartPointer<vtkOBuffer> CtOBuffer(vtkImageData* ct, vtkVolumeProperty* property)
{
  vtkNew<vtkImageDataToOBuffer> convert;
  convert->SetInputData(ct);
  convert->SetOpacityFunction(property->GetScalarOpacity(0)); // air never shows: drop it
  convert->Update();
  auto ob = vtkSmartPointer<vtkOBuffer>::New();
  ob->ShallowCopy(convert->GetOutput());
  return ob;
}

struct Picture
{
  vtkNew<vtkRenderWindow> Window;
  vtkNew<vtkRenderer> Renderer;
  Picture()
  {
    this->Window->SetSize(Size, Size);
    this->Window->SetMultiSamples(0);
    this->Window->AddRenderer(this->Renderer);
    this->Renderer->SetBackground(0, 0, 0);
  }
  void Camera(const double bounds[6])
  {
    this->Renderer->ResetCamera(bounds);
    vtkCamera* c = this->Renderer->GetActiveCamera();
    c->Elevation(-70);
    c->Azimuth(30);
    c->OrthogonalizeViewUp();
    this->Renderer->ResetCamera(bounds);
    c->Zoom(1.3);
  }
  vtkSmartPointer<vtkUnsignedCharArray> Pixels()
  {
    this->Window->Render();
    return obuffer_scene::Pixels(this->Window);
  }
};

/// Writes pixels of a Size x Size window as a PNG into the test's temporary directory, so that
/// a failed comparison can be looked at (reference and ours side by side).
void Save(vtkUnsignedCharArray* pixels, const std::string& name)
{
  vtkNew<vtkImageData> image;
  image->SetDimensions(Size, Size, 1);
  image->GetPointData()->SetScalars(pixels);
  vtkNew<vtkPNGWriter> writer;
  writer->SetInputData(image);
  writer->SetFileName((std::string(OBUFFER_TEMP_DIR) + "/" + name + ".png").c_str());
  writer->Write();
}

void ExpectBaseline(vtkRenderWindow* window, const std::string& name)
{
  vtkNew<vtkTesting> testing;
  testing->AddArgument("-V");
  testing->AddArgument((std::string(OBUFFER_BASELINE_DIR) + "/" + name + ".png").c_str());
  testing->AddArgument("-T");
  testing->AddArgument(OBUFFER_TEMP_DIR);
  testing->SetRenderWindow(window);
  EXPECT_EQ(testing->RegressionTest(10.0), vtkTesting::PASSED) << name;
}

/// Our picture against the reference's pixels: both written to the temporary directory, the
/// PSNR at least `threshold`, and ours against its baseline.
void Compare(Picture& ours, vtkUnsignedCharArray* expected, const std::string& name,
  const std::string& what, double threshold)
{
  auto actual = ours.Pixels();
  Save(expected, name + "-reference");
  Save(actual, name + "-ours");
  const double psnr = Psnr(expected, actual);
  std::cout << what << ": PSNR " << psnr << " dB\n";
  EXPECT_GE(psnr, threshold) << what;
  ExpectBaseline(ours.Window, name);
}

vtkSmartPointer<vtkPolyData> Sphere(const double center[3], double radius)
{
  vtkNew<vtkSphereSource> sphere;
  sphere->SetCenter(center[0], center[1], center[2]);
  sphere->SetRadius(radius);
  sphere->SetThetaResolution(64);
  sphere->SetPhiResolution(64);
  vtkNew<vtkTriangleFilter> triangles;
  triangles->SetInputConnection(sphere->GetOutputPort());
  triangles->Update();
  return triangles->GetOutput();
}
} // namespace

// (a) The CT alone against FixedPoint (sample distance a quarter voxel: its quality setting).
TEST(SplatMapperReferences, CtAgainstFixedPoint)
{
  auto ct = Cranium();
  vtkNew<vtkVolumeProperty> property;
  CtFunctions(property, 0);
  double bounds[6];
  ct->GetBounds(bounds);

  Picture reference;
  AddFixedPoint(reference.Renderer, ct, property, 0.25);
  reference.Camera(bounds);
  auto expected = reference.Pixels();

  Picture ours;
  AddSplats(ours.Renderer, CtOBuffer(ct, property), property, {});
  ours.Camera(bounds);
  Compare(ours, expected, "SplatCtAlone", "(a) against FixedPoint", 28.0);
}

// (b) An opaque sphere through the CT: FixedPoint plus the sphere as a polygonal actor, against
// our mapper plus the same actor (the mapper honours the depth buffer).
TEST(SplatMapperReferences, OpaqueSurfaceThroughCt)
{
  auto ct = Cranium();
  vtkNew<vtkVolumeProperty> property;
  CtFunctions(property, 0);
  double bounds[6];
  ct->GetBounds(bounds);
  // Through the skin on the side the camera sees: part in air, part behind soft tissue.
  const double center[3] = { 0.62 * bounds[1], 0.1 * bounds[3], 0.5 * bounds[5] };
  auto sphere = Sphere(center, 35.0);

  Picture reference;
  AddFixedPoint(reference.Renderer, ct, property, 0.25);
  AddActor(reference.Renderer, sphere, 0.2, 0.5, 1.0, 1.0, false);
  reference.Camera(bounds);
  auto expected = reference.Pixels();

  Picture ours;
  AddSplats(ours.Renderer, CtOBuffer(ct, property), property, {});
  AddActor(ours.Renderer, sphere, 0.2, 0.5, 1.0, 1.0, false);
  ours.Camera(bounds);
  Compare(ours, expected, "SplatCtOpaqueSurface", "(b) against FixedPoint + actor", 28.0);
}

// (c) A translucent sphere inside the CT, merged into the O-buffer as a second source, against
// the GPU ray caster with dual depth peeling for volumes and the sphere as a translucent actor.
TEST(SplatMapperReferences, TranslucentSurfaceInsideCt)
{
  auto ct = Cranium();
  vtkNew<vtkVolumeProperty> property;
  CtFunctions(property, 0);
  SurfaceFunctions(property, 1, 0.2, 0.6, 1.0, 0.5);
  double bounds[6];
  ct->GetBounds(bounds);
  // Half out of the head on the side the camera sees: its outer half in air, its inner half
  // seen through the soft tissue.
  const double center[3] = { 0.5 * bounds[1], 0.12 * bounds[3], 0.5 * bounds[5] };
  auto sphere = Sphere(center, 40.0);

  Picture reference;
  UseDualDepthPeeling(reference.Renderer, reference.Window);
  vtkNew<vtkVolumeProperty> ctOnly;
  CtFunctions(ctOnly, 0);
  AddGpuRayCaster(reference.Renderer, ct, ctOnly, 0.25);
  AddActor(reference.Renderer, sphere, 0.2, 0.6, 1.0, 0.5, true);
  reference.Camera(bounds);
  auto expected = reference.Pixels();

  Picture ours;
  vtkNew<vtkMergeOBuffers> merge;
  merge->AddInputData(CtOBuffer(ct, property));
  merge->AddInputData(sphere); // converted on the way, onto the CT's grid
  merge->Update();
  AddSplats(ours.Renderer, merge->GetOutput(), property, { 1 });
  ours.Camera(bounds);
  Compare(ours, expected, "SplatCtTranslucentSurface",
    "(c) against the GPU ray caster with depth peeling", 25.5);
}

// (d) The cranium with its bone (opaque) and skin (translucent) iso-surfaces merged.
TEST(SplatMapperReferences, CraniumWithBoneAndSkin)
{
  auto ct = Cranium();
  auto bone = CraniumSurface("bone");
  auto skin = CraniumSurface("skin");
  vtkNew<vtkVolumeProperty> property;
  CtFunctions(property, 0);
  SurfaceFunctions(property, 1, 0.95, 0.92, 0.85, 1.0);
  SurfaceFunctions(property, 2, 0.9, 0.6, 0.5, 0.25);
  double bounds[6];
  ct->GetBounds(bounds);

  Picture reference;
  UseDualDepthPeeling(reference.Renderer, reference.Window);
  vtkNew<vtkVolumeProperty> ctOnly;
  CtFunctions(ctOnly, 0);
  AddGpuRayCaster(reference.Renderer, ct, ctOnly, 0.25);
  AddActor(reference.Renderer, bone, 0.95, 0.92, 0.85, 1.0, true);
  AddActor(reference.Renderer, skin, 0.9, 0.6, 0.5, 0.25, true);
  reference.Camera(bounds);
  auto expected = reference.Pixels();

  Picture ours;
  vtkNew<vtkMergeOBuffers> merge;
  merge->AddInputData(CtOBuffer(ct, property));
  merge->AddInputData(bone);
  merge->AddInputData(skin);
  merge->Update();
  AddSplats(ours.Renderer, merge->GetOutput(), property, { 1, 2 });
  ours.Camera(bounds);
  // 23.5 dB here: the bone and skin caps of the cut CT slab coincide and z-fight.
  Compare(ours, expected, "SplatCraniumBoneSkin",
    "(d) against the GPU ray caster with depth peeling", 22.5);
}

// (e) Maximum intensity projection of the whole CT (air kept: a maximum may be a transparent
// sample's, so nothing is dropped) against FixedPoint's, with a grey ramp.
TEST(SplatMapperReferences, MaximumIntensityAgainstFixedPoint)
{
  auto ct = Cranium();
  vtkNew<vtkVolumeProperty> property;
  MipFunctions(property);
  double bounds[6];
  ct->GetBounds(bounds);

  Picture reference;
  AddFixedPoint(
    reference.Renderer, ct, property, 0.25, vtkVolumeMapper::MAXIMUM_INTENSITY_BLEND);
  reference.Camera(bounds);
  auto expected = reference.Pixels();

  Picture ours;
  vtkNew<vtkImageDataToOBuffer> convert;
  convert->SetInputData(ct);
  convert->Update();
  auto mapper = AddSplats(ours.Renderer, convert->GetOutput(), property, {});
  mapper->SetBlendModeToMaximumIntensity();
  ours.Camera(bounds);
  // 29.7 dB here (FixedPoint with nearest-neighbour interpolation is what ours is: the largest
  // scalar of the cells a pixel's ray crosses).
  Compare(ours, expected, "SplatCtMaximumIntensity", "(e) against FixedPoint's MIP", 28.0);
  EXPECT_EQ(mapper->GetLastLevel(), 0);
  // The skips leave out bricks whose scalars can only leave pixels transparent (the air) and
  // bricks whose pixels hold larger scalars already, and change no pixel.
  EXPECT_GT(mapper->GetLastBricksTransparent(), 0);
  EXPECT_GT(mapper->GetLastBricksOccluded(), 0);
  int size[2];
  const float* image = mapper->GetLastImage(size);
  ASSERT_NE(image, nullptr);
  const std::vector<float> skipping(image, image + 4 * size[0] * size[1]);
  mapper->SkipTransparentBricksOff();
  mapper->EarlyTerminationOff();
  ours.Window->Render();
  EXPECT_EQ(mapper->GetLastBricksTransparent(), 0);
  EXPECT_EQ(mapper->GetLastBricksOccluded(), 0);
  image = mapper->GetLastImage(size);
  ASSERT_NE(image, nullptr);
  EXPECT_TRUE(std::equal(skipping.begin(), skipping.end(), image)) << "a skip changed a pixel";
}
