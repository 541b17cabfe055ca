// SPDX-License-Identifier: BSD-3-Clause
// vtkOBufferVolumeMapper on a synthetic volume: every view direction (ties in the visibility
// order), the camera inside the volume, a near plane at the samples, extreme zoom, a parallel
// camera; the switches change the work, not the image; the depth buffer of opaque geometry
// hides what is behind it; the same image on 1 and 2 threads; a slab takes the opacity of its
// thickness; maximum intensity projection covers every pixel with the largest scalar; an
// unsupported blend mode warns.
#include "OBufferTestUtilities.h"
#include "vtkActor.h"
#include "vtkCamera.h"
#include "vtkColorTransferFunction.h"
#include "vtkFloatArray.h"
#include "vtkMergeOBuffers.h"
#include "vtkNew.h"
#include "vtkOBuffer.h"
#include "vtkOBufferBuilder.h"
#include "vtkOBufferVolumeMapper.h"
#include "vtkPiecewiseFunction.h"
#include "vtkPlaneSource.h"
#include "vtkPointData.h"
#include "vtkPolyDataMapper.h"
#include "vtkPolyDataToOBuffer.h"
#include "vtkProperty.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkSMPTools.h"
#include "vtkSmartPointer.h"
#include "vtkSphereSource.h"
#include "vtkUnsignedCharArray.h"
#include "vtkVolume.h"
#include "vtkVolumeProperty.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <vector>

namespace
{
/// One sample per grid point (zero offsets), 48^3 points of spacing 1 (along z `zSpacing`)
/// centred at the origin, with the scalar "Density" = density(x, r) at x, r = |x|; where it is
/// NaN, no sample.
vtkSmartPointer<vtkOBuffer> Volume(
  const std::function<double(const double*, double)>& density, double zSpacing = 1.0)
{
  const int n = 48;
  vtkNew<vtkOBufferBuilder> builder;
  const double origin[3] = { -23.5, -23.5, -23.5 * zSpacing };
  const double spacing[3] = { 1, 1, zSpacing };
  const int dims[3] = { n, n, n };
  builder->SetGrid(origin, spacing, dims, 3, 8);
  vtkNew<vtkFloatArray> values;
  values->SetName("Density");
  for (int k = 0; k < n; ++k)
  {
    for (int j = 0; j < n; ++j)
    {
      for (int i = 0; i < n; ++i)
      {
        const double x[3] = { origin[0] + i, origin[1] + j, origin[2] + k * zSpacing };
        const double v = density(x, std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]));
        if (std::isnan(v))
        {
          continue;
        }
        const int ijk[3] = { i, j, k };
        const double zero[3] = { 0, 0, 0 };
        values->InsertValue(builder->InsertNextSample(ijk, zero), static_cast<float>(v));
      }
    }
  }
  builder->GetSampleData()->SetScalars(values);
  auto ob = vtkSmartPointer<vtkOBuffer>::New();
  EXPECT_TRUE(builder->Finalize(ob));
  return ob;
}

/// A ball of density falling off from the centre, none outside radius 20.
vtkSmartPointer<vtkOBuffer> Ball()
{
  return Volume([](const double* x, double r) {
    // An off-centre bright blob makes the views along opposite axes differ.
    const double blob = std::exp(-((x[0] - 8) * (x[0] - 8) + x[1] * x[1] + x[2] * x[2]) / 30.0);
    return r > 20.0 ? std::nan("") : 1.0 - r / 20.0 + 2.0 * blob;
  });
}

/// A spherical shell one voxel thick (|r - 20| < 0.5, scalar 100) in air (scalar 0, every
/// voxel a sample, as a CT converted without dropping any).
vtkSmartPointer<vtkOBuffer> Shell()
{
  return Volume([](const double*, double r) { return std::fabs(r - 20.0) < 0.5 ? 100.0 : 0.0; });
}

struct Scene
{
  vtkNew<vtkRenderWindow> Window;
  vtkNew<vtkRenderer> Renderer;
  vtkNew<vtkVolume> Volume;
  vtkNew<vtkVolumeProperty> Property;
  vtkNew<vtkOBufferVolumeMapper> Mapper;

  explicit Scene(vtkOBuffer* ob)
  {
    vtkNew<vtkColorTransferFunction> color;
    color->AddRGBPoint(0.0, 0.2, 0.3, 1.0);
    color->AddRGBPoint(1.0, 1.0, 0.9, 0.3);
    color->AddRGBPoint(3.0, 1.0, 0.2, 0.1);
    vtkNew<vtkPiecewiseFunction> opacity;
    opacity->AddPoint(0.0, 0.0);
    opacity->AddPoint(0.3, 0.02);
    opacity->AddPoint(3.0, 0.3);
    this->Property->SetColor(color);
    this->Property->SetScalarOpacity(opacity);
    this->Mapper->SetInputData(ob);
    this->Volume->SetMapper(this->Mapper);
    this->Volume->SetProperty(this->Property);
    this->Renderer->AddVolume(this->Volume);
    this->Renderer->SetBackground(0, 0, 0);
    this->Window->SetSize(160, 160);
    this->Window->SetMultiSamples(0);
    this->Window->AddRenderer(this->Renderer);
  }

  /// Component 0 as an opaque, shaded surface of one colour.
  void DrawAsOpaqueSurface()
  {
    vtkNew<vtkColorTransferFunction> color;
    color->AddRGBPoint(0.0, 0.9, 0.8, 0.6);
    vtkNew<vtkPiecewiseFunction> opacity;
    opacity->AddPoint(0.0, 1.0);
    this->Property->SetColor(color);
    this->Property->SetScalarOpacity(opacity);
    this->Property->ShadeOn();
    this->Mapper->SetSurfaceComponent(0, true);
  }

  /// Look at the origin from `direction` at `distance`.
  void View(const double direction[3], double distance, bool parallel = false)
  {
    vtkCamera* c = this->Renderer->GetActiveCamera();
    c->SetFocalPoint(0, 0, 0);
    c->SetPosition(direction[0] * distance, direction[1] * distance, direction[2] * distance);
    const bool alongY = std::fabs(direction[1]) > 0.9 && std::fabs(direction[0]) < 0.1;
    c->SetViewUp(alongY ? 0 : 0, alongY ? 0 : 1, alongY ? 1 : 0);
    c->SetParallelProjection(parallel);
    c->SetParallelScale(30);
    c->SetViewAngle(30);
    this->Renderer->ResetCameraClippingRange();
  }

  std::vector<float> Render()
  {
    this->Window->Render();
    int size[2];
    const float* image = this->Mapper->GetLastImage(size);
    EXPECT_NE(image, nullptr);
    return image ? std::vector<float>(image, image + 4 * size[0] * size[1]) : std::vector<float>();
  }
};

double Psnr(const std::vector<float>& a, const std::vector<float>& b)
{
  double mse = 0.0;
  for (size_t i = 0; i < a.size(); ++i)
  {
    mse += (a[i] - b[i]) * (a[i] - b[i]);
  }
  mse /= a.size();
  return mse > 0 ? 10.0 * std::log10(1.0 / mse) : 200.0;
}

double Coverage(const std::vector<float>& image)
{
  double alpha = 0.0;
  for (size_t i = 3; i < image.size(); i += 4)
  {
    alpha += image[i];
  }
  return alpha / (image.size() / 4);
}

double LeastOpacity(const std::vector<float>& image)
{
  double least = 1.0;
  for (size_t i = 3; i < image.size(); i += 4)
  {
    least = std::min(least, static_cast<double>(image[i]));
  }
  return least;
}

bool AllFinite(const std::vector<float>& image)
{
  for (float v : image)
  {
    if (!std::isfinite(v) || v < -1e-6f || v > 1.0f + 1e-4f)
    {
      return false;
    }
  }
  return true;
}
} // namespace

// Along each axis and each diagonal the ball is drawn, finite; opposite views are mirror
// images where the data is mirror-symmetric in the view plane and differ in depth order.
TEST(SplatMapperStability, ViewsAlongAxesAndDiagonals)
{
  auto ob = Ball();
  Scene scene(ob);
  const double s = 1.0 / std::sqrt(3.0);
  const double directions[][3] = { { 1, 0, 0 }, { -1, 0, 0 }, { 0, 1, 0 }, { 0, -1, 0 },
    { 0, 0, 1 }, { 0, 0, -1 }, { s, s, s }, { -s, -s, -s }, { s, -s, s }, { -s, s, -s } };
  for (const auto& d : directions)
  {
    scene.View(d, 120.0);
    const auto image = scene.Render();
    ASSERT_TRUE(AllFinite(image));
    // The ball covers about pi 20^2 / (view width)^2 of the image.
    EXPECT_GT(Coverage(image), 0.05) << d[0] << " " << d[1] << " " << d[2];
  }
  // +z and -z: the blob at x = +8 is seen at mirrored screen positions.
  const double plusZ[3] = { 0, 0, 1 }, minusZ[3] = { 0, 0, -1 };
  scene.View(plusZ, 120.0);
  const auto a = scene.Render();
  scene.View(minusZ, 120.0);
  const auto b = scene.Render();
  std::vector<float> mirrored(b.size());
  const int w = 160;
  for (int y = 0; y < w; ++y)
  {
    for (int x = 0; x < w; ++x)
    {
      for (int c = 0; c < 4; ++c)
      {
        mirrored[4 * (y * w + x) + c] = b[4 * (y * w + (w - 1 - x)) + c];
      }
    }
  }
  EXPECT_GT(Psnr(a, mirrored), 30.0) << "front-to-back order differs between opposite views";
}

// Camera inside the volume, near plane at the samples, extreme zoom in and out, parallel.
TEST(SplatMapperStability, CameraInsideZoomAndParallel)
{
  auto ob = Ball();
  Scene scene(ob);
  const double d[3] = { 0.3, 0.4, 0.866 };
  for (double distance : { 5.0, 0.5, 1e-3 }) // inside the ball
  {
    scene.View(d, distance);
    scene.Renderer->GetActiveCamera()->SetClippingRange(1e-4, 500);
    const auto image = scene.Render();
    ASSERT_TRUE(AllFinite(image)) << distance;
    // From the centre every ray crosses 20 units of the ball, whose opacity along them adds
    // up to an optical depth of about 0.7: half the light, not nothing.
    EXPECT_GT(Coverage(image), 0.3) << "inside the ball every pixel sees it";
  }
  scene.View(d, 120.0);
  scene.Renderer->GetActiveCamera()->SetClippingRange(119.0, 200); // near plane in the ball
  ASSERT_TRUE(AllFinite(scene.Render()));
  for (double zoom : { 1e-3, 1e3 })
  {
    scene.View(d, 120.0);
    scene.Renderer->GetActiveCamera()->Zoom(zoom);
    scene.Renderer->ResetCameraClippingRange();
    const auto image = scene.Render();
    ASSERT_TRUE(AllFinite(image)) << zoom;
  }
  scene.View(d, 120.0, true);
  const auto parallel = scene.Render();
  ASSERT_TRUE(AllFinite(parallel));
  EXPECT_GT(Coverage(parallel), 0.05);
}

// The mapper draws only the rectangle its splats can touch, each pixel where it was rendered,
// premultiplied "over" what is there: what the window shows is the mapper's image c over the
// background b, c + (1 - alpha) b rounded to 8 bits (within one level), pixel for pixel, over
// black and over a blue, for the ball small and off-centre, filling the window, cut by its
// edges, from inside it, and small with maximum intensity projection. (VTK's
// display helper, which resampled the image a texel short of its rectangle, failed every view
// by 2 to 10 levels; a rectangle 4 pixels short fails two views, by 4 and 93.)
TEST(SplatMapperStability, DrawnRectangleShowsTheWholeImage)
{
  auto ob = Ball();
  Scene scene(ob);
  const double d[3] = { 0.3, 0.4, 0.866 };
  struct Camera
  {
    double Distance, Zoom, Pan;
    bool MaximumIntensity; // cells' images, not footprints, reach the pixels
  };
  for (const Camera& view : { Camera{ 400.0, 1.0, 60.0, false }, Camera{ 120.0, 1.0, 0.0, false },
         Camera{ 120.0, 3.0, 10.0, false }, Camera{ 1.0, 1.0, 0.0, false },
         Camera{ 400.0, 1.0, 60.0, true } })
  {
    scene.Mapper->SetBlendMode(view.MaximumIntensity ? vtkVolumeMapper::MAXIMUM_INTENSITY_BLEND
                                                     : vtkVolumeMapper::COMPOSITE_BLEND);
    scene.View(d, view.Distance);
    vtkCamera* camera = scene.Renderer->GetActiveCamera();
    camera->Zoom(view.Zoom);
    double focal[3], position[3];
    camera->GetFocalPoint(focal);
    camera->GetPosition(position);
    focal[0] += view.Pan; // the ball off the image's centre
    position[0] += view.Pan;
    camera->SetFocalPoint(focal);
    camera->SetPosition(position);
    camera->SetClippingRange(std::min(0.5, view.Distance / 2), 1000);
    for (const double background : { 0.0, 1.0 })
    {
      const double b[3] = { 0.2 * background, 0.4 * background, 0.6 * background };
      scene.Renderer->SetBackground(b[0], b[1], b[2]);
      const auto image = scene.Render();
      ASSERT_TRUE(AllFinite(image));
      ASSERT_GT(Coverage(image), 0.0) << view.Distance;
      vtkNew<vtkUnsignedCharArray> pixels;
      ASSERT_EQ(scene.Window->GetRGBACharPixelData(0, 0, 159, 159, 0, pixels), VTK_OK);
      ASSERT_EQ(pixels->GetNumberOfValues(), 4 * 160 * 160);
      const unsigned char* shown = pixels->GetPointer(0);
      int worst = 0;
      for (int i = 0; i < 160 * 160; ++i)
      {
        const float alpha = std::max(0.0f, std::min(1.0f, image[4 * i + 3]));
        for (int c = 0; c < 3; ++c)
        {
          const float value = std::max(0.0f, std::min(1.0f, image[4 * i + c]));
          const float over = value + (1.0f - alpha) * static_cast<float>(b[c]);
          const int expected = static_cast<int>(std::min(1.0f, over) * 255.0f + 0.5f);
          worst = std::max(worst, std::abs(shown[4 * i + c] - expected));
        }
      }
      EXPECT_LE(worst, 1) << "distance " << view.Distance << ", zoom " << view.Zoom
                          << (view.MaximumIntensity ? ", maximum intensity" : "")
                          << (background > 0.0 ? ", over blue" : ", over black");
    }
  }
  scene.Renderer->SetBackground(0, 0, 0);
}

// The same views with every sample a disk, opaque and translucent: at the near plane a disk is
// far wider than the image (its row spans are clipped to it), and from inside the ball every
// pixel, not only most, takes at least the surface's opacity.
TEST(SplatMapperStability, SurfaceDisksInsideAtTheNearPlaneAndZoomed)
{
  auto ob = Ball();
  Scene scene(ob);
  scene.DrawAsOpaqueSurface();
  const double d[3] = { 0.3, 0.4, 0.866 };
  for (double alpha : { 1.0, 0.3 })
  {
    vtkNew<vtkPiecewiseFunction> opacity;
    opacity->AddPoint(0.0, alpha);
    scene.Property->SetScalarOpacity(opacity);
    for (double distance : { 5.0, 1e-3 })
    {
      scene.View(d, distance);
      scene.Renderer->GetActiveCamera()->SetClippingRange(1e-4, 500);
      const auto image = scene.Render();
      ASSERT_TRUE(AllFinite(image)) << alpha << " " << distance;
      EXPECT_GT(LeastOpacity(image), 0.99 * alpha) << alpha << " " << distance;
    }
    scene.View(d, 120.0);
    scene.Renderer->GetActiveCamera()->Zoom(1e3);
    scene.Renderer->ResetCameraClippingRange();
    const auto zoomed = scene.Render();
    ASSERT_TRUE(AllFinite(zoomed)) << alpha;
    EXPECT_GT(LeastOpacity(zoomed), 0.99 * alpha) << "zoomed into the ball's centre";
  }
}

// The switches trade work, not pixels.
TEST(SplatMapperStability, SwitchesKeepTheImage)
{
  auto ob = Ball();
  Scene scene(ob);
  const double d[3] = { 0.48, 0.6, 0.64 };
  scene.View(d, 110.0);
  // Work is counted on one thread: on more, rows handed from one thread to another have the
  // bricks across their boundary warped by both, as often as the threads' timing makes.
  std::vector<float> reference;
  vtkSMPTools::LocalScope(vtkSMPTools::Config{ 1 }, [&]() { reference = scene.Render(); });
  const vtkIdType warped = scene.Mapper->GetLastSamplesWarped();

  scene.Mapper->UseLookupTableWarpingOff();
  EXPECT_GT(Psnr(reference, scene.Render()), 60.0) << "lookup tables vs the full transform";
  scene.Mapper->UseLookupTableWarpingOn();

  scene.Mapper->CullOutsideFrustumOff();
  EXPECT_GT(Psnr(reference, scene.Render()), 60.0);
  scene.Mapper->CullOutsideFrustumOn();

  scene.Mapper->SkipTransparentBricksOff();
  EXPECT_GT(Psnr(reference, scene.Render()), 60.0);
  scene.Mapper->SkipTransparentBricksOn();

  scene.Mapper->EarlyTerminationOff();
  std::vector<float> all;
  vtkSMPTools::LocalScope(vtkSMPTools::Config{ 1 }, [&]() { all = scene.Render(); });
  EXPECT_GT(Psnr(reference, all), 40.0) << "early termination stops at 1 - 255 / 32768";
  EXPECT_GE(scene.Mapper->GetLastSamplesWarped(), warped);
  scene.Mapper->EarlyTerminationOn();

  // Zoomed in on one side, culling leaves out bricks and warps fewer samples.
  scene.Renderer->GetActiveCamera()->Zoom(4.0);
  scene.Renderer->GetActiveCamera()->Azimuth(8.0);
  scene.Render();
  EXPECT_GT(scene.Mapper->GetLastBricksCulled(), 0);

  // A transfer function that hides the outer shell makes its bricks transparent.
  vtkPiecewiseFunction* opacity = scene.Property->GetScalarOpacity();
  opacity->RemoveAllPoints();
  opacity->AddPoint(0.0, 0.0);
  opacity->AddPoint(1.2, 0.0);
  opacity->AddPoint(3.0, 0.5);
  scene.View(d, 110.0);
  const auto skipped = scene.Render();
  EXPECT_GT(scene.Mapper->GetLastBricksTransparent(), 0);
  // Inside the visible bricks only the visible samples are walked; the image is the same.
  scene.Mapper->SkipTransparentBricksOff();
  EXPECT_GT(Psnr(skipped, scene.Render()), 60.0);
  EXPECT_EQ(scene.Mapper->GetLastBricksTransparent(), 0);
}

// A slab of n layers of one opacity a per unit length, seen face-on, takes 1 - (1 - a)^n, as
// the volume rendering integral gives: a layer's footprints sum to one on average over the
// pixels' phases against the samples. "Over" within a layer takes a little less, 1 - exp(-a)
// at worst, where many footprints overlap. (Normalized by the full Gaussian, not by the part
// inside the footprint's cut, a layer summed to 0.91 and the slab took 9-11 % less.)
TEST(SplatMapperStability, SlabTakesTheOpacityOfItsThickness)
{
  for (int layers : { 1, 4 })
  {
    auto slab = Volume([layers](const double* x, double) {
      return std::fabs(x[2] - 0.5 * (layers % 2)) < 0.5 * layers ? 1.0 : std::nan("");
    });
    Scene scene(slab);
    vtkNew<vtkColorTransferFunction> white;
    white->AddRGBPoint(0.0, 1.0, 1.0, 1.0);
    vtkNew<vtkPiecewiseFunction> opacity;
    const double a = 0.1;
    opacity->AddPoint(0.0, a);
    opacity->AddPoint(2.0, a);
    scene.Property->SetColor(white);
    scene.Property->SetScalarOpacity(opacity);
    scene.Property->SetScalarOpacityUnitDistance(1.0); // the spacing: one cell, one a
    const double d[3] = { 0, 0, 1 };
    scene.View(d, 100.0, true);
    // 2.55 pixels per cell: the samples fall on many phases against the pixels (at 8 pixels
    // per 3 cells, on three only, and the cut footprint's mass depends on the phase).
    scene.Renderer->GetActiveCamera()->SetParallelScale(80.0 / 2.55);
    const auto image = scene.Render();
    ASSERT_EQ(image.size(), 4u * 160 * 160);
    // The middle 64 x 64 pixels, far from the slab's edges (48 cells, 122 pixels wide).
    double sum = 0.0, lowest = 1.0, highest = 0.0;
    for (int y = 48; y < 112; ++y)
    {
      for (int x = 48; x < 112; ++x)
      {
        const double alpha = image[4 * (y * 160 + x) + 3];
        sum += alpha;
        lowest = std::min(lowest, alpha);
        highest = std::max(highest, alpha);
      }
    }
    const double expected = 1.0 - std::pow(1.0 - a, layers);
    // The mean within 1 % above and a / 2 + 1 % below (measured: 2.2 % and 1.9 % below); a
    // pixel within 20 % below and 10 % above, the ripple of a footprint cut at 0.9 cells
    // (measured: -17 % and +5 %).
    const double mean = sum / (64 * 64);
    EXPECT_LT(mean, 1.01 * expected) << layers << " layers";
    EXPECT_GT(mean, (1.0 - 0.5 * a - 0.01) * expected) << layers << " layers";
    EXPECT_GT(lowest, 0.8 * expected) << layers << " layers";
    EXPECT_LT(highest, 1.10 * expected) << layers << " layers";
  }
}

// A volume sample's footprint is the image of a Gaussian whose sigma along each grid axis is
// 0.6 x VolumeFootprint x the spacing there (cells three times as deep as wide here, as a CT's
// slices are deeper than wide; the cranium's 1.5 times), cut at 2 sigma: the second moments
// of one sample's image are 0.7737 (a Gaussian cut at 2 sigma keeps that share of its
// variance) times J diag(sigma^2) J^T, J the pixels per world unit along each axis from
// vtkRenderer::WorldToDisplay, for a view oblique to all three axes; its centre is where
// WorldToDisplay puts the sample. (The isotropic kernel of the cells' mean size used before
// made every footprint round, moments 32.6, 0, 32.6 against 65.1, 36.9, 43.2, and fails this.)
TEST(SplatMapperStability, FootprintIsTheImageOfTheCellsGaussian)
{
  const double spacing[3] = { 1.0, 1.0, 3.0 };
  const double position[3] = { 0.5, 0.5, 1.5 }; // a grid point: -23.5 + 24, -70.5 + 3 x 24
  auto one = Volume(
    [&](const double* x, double) {
      const bool here = std::fabs(x[0] - position[0]) < 0.1 &&
        std::fabs(x[1] - position[1]) < 0.1 && std::fabs(x[2] - position[2]) < 0.1;
      return here ? 1.0 : std::nan("");
    },
    spacing[2]);
  ASSERT_EQ(one->GetNumberOfSamples(), 1);
  Scene scene(one);
  vtkNew<vtkColorTransferFunction> white;
  white->AddRGBPoint(0.0, 1.0, 1.0, 1.0);
  vtkNew<vtkPiecewiseFunction> opacity;
  opacity->AddPoint(0.0, 0.01); // faint: one sample's alpha is its weights
  opacity->AddPoint(2.0, 0.01);
  scene.Property->SetColor(white);
  scene.Property->SetScalarOpacity(opacity);
  double d[3] = { 0.5, 0.6, 0.62 };
  vtkMath::Normalize(d);
  // 10 pixels per unit (rows of the footprint up to 18 pixels long, each its own weights), and
  // 1.33 (rows of up to 4 pixels, weights by recurrence; there the pixels' sampling of a
  // Gaussian of about one pixel moves its moments by up to 4 % and its centre by 0.06 pixels,
  // the same with rows of their own weights).
  for (const double parallelScale : { 8.0, 60.0 })
  {
    const bool fine = parallelScale < 10.0;
    const double moments = fine ? 0.03 : 0.06, offCentre = fine ? 0.05 : 0.1;
    scene.View(d, 100.0, true);
    scene.Renderer->GetActiveCamera()->SetParallelScale(parallelScale);
    const auto image = scene.Render();
    ASSERT_EQ(image.size(), 4u * 160 * 160);
    double sum = 0.0, mx = 0.0, my = 0.0;
    for (int y = 0; y < 160; ++y)
    {
      for (int x = 0; x < 160; ++x)
      {
        const double alpha = image[4 * (y * 160 + x) + 3];
        sum += alpha;
        mx += alpha * x;
        my += alpha * y;
      }
    }
    ASSERT_GT(sum, 0.0);
    mx /= sum;
    my /= sum;
    double cxx = 0.0, cxy = 0.0, cyy = 0.0;
    for (int y = 0; y < 160; ++y)
    {
      for (int x = 0; x < 160; ++x)
      {
        const double alpha = image[4 * (y * 160 + x) + 3];
        cxx += alpha * (x - mx) * (x - mx);
        cxy += alpha * (x - mx) * (y - my);
        cyy += alpha * (y - my) * (y - my);
      }
    }
    cxx /= sum;
    cxy /= sum;
    cyy /= sum;
    // The camera's pixels per world unit along each axis, by differences of WorldToDisplay.
    auto display = [&](const double* p, double* out) {
      scene.Renderer->SetWorldPoint(p[0], p[1], p[2], 1.0);
      scene.Renderer->WorldToDisplay();
      scene.Renderer->GetDisplayPoint(out);
    };
    double centre[3];
    display(position, centre);
    double exx = 0.0, exy = 0.0, eyy = 0.0;
    for (int a = 0; a < 3; ++a)
    {
      double p[3] = { position[0], position[1], position[2] }, q[3];
      p[a] += 1.0;
      display(p, q);
      const double jx = q[0] - centre[0], jy = q[1] - centre[1];
      const double sigma = 0.6 * scene.Mapper->GetVolumeFootprint() * spacing[a];
      exx += sigma * sigma * jx * jx;
      exy += sigma * sigma * jx * jy;
      eyy += sigma * sigma * jy * jy;
    }
    const double kept = 0.7737; // variance of N(0, 1) cut at +-2
    // Pixel centres are at display coordinates + 0.5.
    EXPECT_NEAR(mx, centre[0] - 0.5, offCentre) << parallelScale;
    EXPECT_NEAR(my, centre[1] - 0.5, offCentre) << parallelScale;
    const double scale = std::sqrt(exx * eyy);
    EXPECT_NEAR(cxx, kept * exx, moments * kept * exx) << parallelScale;
    EXPECT_NEAR(cyy, kept * eyy, moments * kept * eyy) << parallelScale;
    EXPECT_NEAR(cxy, kept * exy, moments * kept * scale) << parallelScale;
  }
}

// An opaque plane in front of the ball's right half hides it there; one through the ball hides
// only what is behind it.
TEST(SplatMapperStability, RespectsTheDepthBuffer)
{
  auto ob = Ball();
  Scene scene(ob);
  const double d[3] = { 0, 0, 1 };
  scene.View(d, 120.0);
  const auto open = scene.Render();
  vtkNew<vtkPlaneSource> plane;
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputConnection(plane->GetOutputPort());
  vtkNew<vtkActor> actor;
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(0, 1, 0);
  scene.Renderer->AddActor(actor);
  auto halves = [&](const std::vector<float>& image, double& left, double& right) {
    left = right = 0;
    const int w = 160;
    for (int y = 40; y < 120; ++y)
    {
      for (int x = 20; x < 70; ++x)
      {
        left += image[4 * (y * w + x) + 3];
      }
      for (int x = 90; x < 140; ++x)
      {
        right += image[4 * (y * w + x) + 3];
      }
    }
  };
  double leftOpen, rightOpen;
  halves(open, leftOpen, rightOpen);
  for (double z : { 25.0, 5.0 })
  {
    plane->SetOrigin(0, -40, z);
    plane->SetPoint1(40, -40, z);
    plane->SetPoint2(0, 40, z);
    scene.View(d, 120.0);
    double left, right;
    halves(scene.Render(), left, right);
    EXPECT_NEAR(left, leftOpen, 1e-3 * leftOpen + 1e-6) << "the uncovered half is unchanged";
    if (z > 20)
    {
      EXPECT_LT(right, 1e-6) << "nothing of the ball is in front of the plane";
    }
    else
    {
      EXPECT_GT(right, 0.1 * rightOpen) << "the part in front of the plane stays";
      EXPECT_LT(right, 0.9 * rightOpen) << "the part behind it goes";
    }
  }
}

TEST(SplatMapperStability, SameImageOnOneTwoAndFourThreads)
{
  auto ob = Ball();
  Scene scene(ob);
  const double d[3] = { 0.48, 0.6, 0.64 };
  scene.View(d, 110.0);
  std::vector<float> one, two, four;
  vtkSMPTools::LocalScope(vtkSMPTools::Config{ 1 }, [&]() { one = scene.Render(); });
  scene.Mapper->Modified();
  vtkSMPTools::LocalScope(vtkSMPTools::Config{ 2 }, [&]() { two = scene.Render(); });
  ASSERT_EQ(one.size(), two.size());
  EXPECT_EQ(one, two);
  // Two threads draw two strips: the brick rows off a strip are left out of it, unseen.
  EXPECT_GT(scene.Mapper->GetLastRowsSkipped(), 0);
  // Four strips (more threads than this machine's cores): other bounds, the same image.
  scene.Mapper->Modified();
  vtkSMPTools::LocalScope(vtkSMPTools::Config{ 4 }, [&]() { four = scene.Render(); });
  EXPECT_EQ(one, four);
}

// The strips' bounds come from an estimate of their work that misses early termination: with
// an opaque (and, for maximum intensity, uniform) lower half in front of the view and a
// translucent, noisy upper half, the lower strip's thread is done long before the upper one,
// which hands it rows at a brick boundary. The image
// stays that of one thread, composited and (maximum intensity) resolved row by row, on two and
// four threads. Handovers need both threads running at once; a few renders make that sure.
TEST(SplatMapperStability, RowsHandedToAnIdleThreadLeaveTheImageUnchanged)
{
  auto ob = Volume([](const double* x, double r) {
    // Noise in the upper half: maximum intensity leaves out few of its bricks there.
    const double noise = std::fabs(std::sin(12.9898 * x[0] + 78.233 * x[1] + 37.719 * x[2]));
    return r > 23.0 ? std::nan("") : (x[1] < 0.0 ? 3.0 : 0.3 + 0.2 * noise);
  });
  Scene scene(ob);
  // Cells of 8 pixels: frames long enough that a thread asks while much of the other's work is
  // left, however late the second thread starts.
  scene.Window->SetSize(480, 480);
  const double d[3] = { 0.1, 0.15, 0.98 };
  scene.View(d, 110.0);
  for (const bool maximum : { false, true })
  {
    if (maximum)
    {
      scene.Mapper->SetBlendModeToMaximumIntensity();
    }
    std::vector<float> one;
    vtkSMPTools::LocalScope(vtkSMPTools::Config{ 1 }, [&]() { one = scene.Render(); });
    EXPECT_EQ(scene.Mapper->GetLastStripHandovers(), 0);
    for (const int threads : { 2, 4 })
    {
      // Frames in one scope: its threads, once started, are there from a frame's start.
      vtkIdType handovers = 0;
      vtkSMPTools::LocalScope(vtkSMPTools::Config{ threads }, [&]() {
        for (int attempt = 0; attempt < 20 && handovers == 0; ++attempt)
        {
          scene.Mapper->Modified();
          EXPECT_EQ(scene.Render(), one) << threads << " threads, maximum intensity " << maximum;
          handovers += scene.Mapper->GetLastStripHandovers();
        }
      });
      EXPECT_GT(handovers, 0) << threads << " threads, maximum intensity " << maximum;
    }
  }
}

// A translucent sphere converted without any array (no scalars: every sample takes the colour
// and opacity at 0) drawn as a surface: each pixel inside its silhouette sees two layers, the
// front and the back, so its opacity is 1 - (1 - a)^2 however many disks overlap there.
TEST(SplatMapperStability, TranslucentSurfaceTakesItsOpacityOncePerLayer)
{
  vtkNew<vtkSphereSource> source;
  source->SetRadius(20.0);
  source->SetThetaResolution(48);
  source->SetPhiResolution(48);
  vtkNew<vtkPolyDataToOBuffer> convert;
  convert->SetInputConnection(source->GetOutputPort());
  convert->SetResolution(64);
  convert->Update();
  vtkOBuffer* sphere = convert->GetOutput();
  ASSERT_GT(sphere->GetNumberOfSamples(), 1000);
  ASSERT_EQ(sphere->GetPointData()->GetScalars(), nullptr);

  Scene scene(sphere);
  const double a = 0.4;
  vtkNew<vtkColorTransferFunction> color;
  color->AddRGBPoint(0.0, 0.2, 0.6, 1.0);
  vtkNew<vtkPiecewiseFunction> opacity;
  opacity->AddPoint(0.0, a);
  scene.Property->SetColor(color);
  scene.Property->SetScalarOpacity(opacity);
  scene.Mapper->SetSurfaceComponent(0, true);
  const int w = 160;
  const double k = 1.0 / std::sqrt(3.0);
  const std::array<std::array<double, 3>, 2> directions = { { { 0, 0, 1 }, { k, k, k } } };
  for (const auto& direction : directions)
  {
    const double* d = direction.data();
    scene.View(d, 200.0, true); // parallel scale 30: the sphere's radius is 20/30 of half the view
    const std::vector<float> image = scene.Render();
    ASSERT_EQ(image.size(), size_t(4 * w * w));
    const double expected = 1.0 - (1.0 - a) * (1.0 - a);
    double lo = 1.0, hi = 0.0;
    for (int y = 0; y < w; ++y)
    {
      for (int x = 0; x < w; ++x)
      {
        const double r = std::hypot(x + 0.5 - w / 2.0, y + 0.5 - w / 2.0) / (w / 2.0 * 20.0 / 30.0);
        if (r < 0.8) // inside the silhouette, away from its rim (grazing, a layer is thick)
        {
          lo = std::min(lo, double(image[4 * (y * w + x) + 3]));
          hi = std::max(hi, double(image[4 * (y * w + x) + 3]));
        }
      }
    }
    EXPECT_NEAR(lo, expected, 0.02) << "direction " << d[0] << " " << d[1] << " " << d[2];
    EXPECT_NEAR(hi, expected, 0.02) << "direction " << d[0] << " " << d[1] << " " << d[2];
  }
}

// An opaque surface hides its back half: early termination by 8 x 8-pixel tiles leaves out
// the bricks behind the opaque front, without changing the image.
TEST(SplatMapperStability, OpaqueFrontHidesTheBricksBehindIt)
{
  vtkNew<vtkSphereSource> source;
  source->SetRadius(20.0);
  source->SetThetaResolution(64);
  source->SetPhiResolution(64);
  vtkNew<vtkPolyDataToOBuffer> convert;
  convert->SetInputConnection(source->GetOutputPort());
  convert->SetResolution(128);
  convert->Update();
  Scene scene(convert->GetOutput());
  scene.DrawAsOpaqueSurface();
  scene.Window->SetSize(320, 320);
  const double d[3] = { 0.3, 0.5, 0.81 };
  scene.View(d, 90.0);
  const auto skipping = scene.Render();
  const vtkIdType warped = scene.Mapper->GetLastSamplesWarped();
  EXPECT_GT(scene.Mapper->GetLastBricksOccluded(), 0);
  scene.Mapper->EarlyTerminationOff();
  const auto all = scene.Render();
  EXPECT_EQ(scene.Mapper->GetLastBricksOccluded(), 0);
  EXPECT_LT(warped, 0.8 * scene.Mapper->GetLastSamplesWarped());
  EXPECT_GT(Psnr(all, skipping), 60.0);
}

// A volume and a translucent surface merged in either order give the same image (each
// source keeps its own transfer functions; only the SourceId values swap).
TEST(SplatMapperStability, MergeOrderDoesNotChangeTheImage)
{
  auto ball = Ball();
  vtkNew<vtkSphereSource> source;
  source->SetCenter(6.0, 0.0, 0.0);
  source->SetRadius(12.0);
  source->SetThetaResolution(48);
  source->SetPhiResolution(48);
  source->Update();
  std::vector<float> images[2];
  for (int order = 0; order < 2; ++order)
  {
    vtkNew<vtkMergeOBuffers> merge;
    if (order == 0)
    {
      merge->AddInputData(ball);
      merge->AddInputData(source->GetOutput());
    }
    else
    {
      merge->AddInputData(source->GetOutput());
      merge->AddInputData(ball);
    }
    merge->SetGridInput(order == 0 ? 0 : 1); // the ball's grid either way
    merge->Update();
    Scene scene(merge->GetOutput());
    const int volume = order == 0 ? 0 : 1, surface = 1 - volume;
    vtkNew<vtkColorTransferFunction> ballColor;
    ballColor->AddRGBPoint(0.0, 0.2, 0.3, 1.0);
    ballColor->AddRGBPoint(3.0, 1.0, 0.2, 0.1);
    vtkNew<vtkPiecewiseFunction> ballOpacity;
    ballOpacity->AddPoint(0.0, 0.0);
    ballOpacity->AddPoint(3.0, 0.3);
    vtkNew<vtkColorTransferFunction> sphereColor;
    sphereColor->AddRGBPoint(0.0, 0.9, 0.9, 0.2);
    vtkNew<vtkPiecewiseFunction> sphereOpacity;
    sphereOpacity->AddPoint(0.0, 0.4);
    scene.Property->SetColor(volume, ballColor);
    scene.Property->SetScalarOpacity(volume, ballOpacity);
    scene.Property->SetColor(surface, sphereColor);
    scene.Property->SetScalarOpacity(surface, sphereOpacity);
    scene.Mapper->SetSurfaceComponent(surface, true);
    const double d[3] = { 0.48, 0.6, 0.64 };
    scene.View(d, 110.0);
    images[order] = scene.Render();
    EXPECT_GT(Coverage(images[order]), 0.05);
  }
  EXPECT_GT(Psnr(images[0], images[1]), 40.0);
}

// The level of detail (paper §5): a sphere whose cells project to 0.42 pixels is drawn from
// the level whose cells are at most LevelOfDetailCellPixels (2.5) pixels, level 2 (1.67
// pixels), with a quarter of the warping or less and the same picture; with the eye inside
// the bounds, with LevelOfDetail off, and for a new input the level follows the rule again; a
// volume is coarsened by the same rule.
TEST(SplatMapperStability, LevelOfDetailWhereSamplesCrowdThePixels)
{
  auto sphereAt = [](int resolution) {
    vtkNew<vtkSphereSource> source;
    source->SetRadius(20.0);
    source->SetThetaResolution(96);
    source->SetPhiResolution(96);
    vtkNew<vtkPolyDataToOBuffer> convert;
    convert->SetInputConnection(source->GetOutputPort());
    convert->SetResolution(resolution);
    convert->Update();
    auto ob = vtkSmartPointer<vtkOBuffer>::New();
    ob->ShallowCopy(convert->GetOutput());
    return ob;
  };
  Scene scene(sphereAt(256));
  scene.DrawAsOpaqueSurface();
  const double d[3] = { 0.3, 0.5, 0.81 };
  // Parallel scale 30 on 160 pixels: 2.67 pixels per unit; cells of 40.6 / 256 units (the
  // sphere's bounds over the resolution) are 0.42 pixels.
  scene.View(d, 200.0, true);
  EXPECT_TRUE(scene.Mapper->GetLevelOfDetail()); // the default
  const auto coarse = scene.Render();
  EXPECT_EQ(scene.Mapper->GetLastLevel(), 2);
  const vtkIdType coarseWarped = scene.Mapper->GetLastSamplesWarped();
  scene.Mapper->LevelOfDetailOff();
  const auto full = scene.Render();
  EXPECT_EQ(scene.Mapper->GetLastLevel(), 0);
  EXPECT_LT(coarseWarped, scene.Mapper->GetLastSamplesWarped() / 4);
  EXPECT_GT(Psnr(coarse, full), 30.0);
  EXPECT_NEAR(Coverage(coarse), Coverage(full), 0.01 * Coverage(full));
  EXPECT_TRUE(AllFinite(coarse));
  scene.Mapper->LevelOfDetailOn();

  // Coarsen only below half a pixel: level 1 (0.84 pixels).
  scene.Mapper->SetLevelOfDetailCellPixels(1.0);
  scene.Render();
  EXPECT_EQ(scene.Mapper->GetLastLevel(), 1);
  scene.Mapper->SetLevelOfDetailCellPixels(2.5);

  // The eye at the centre, inside the samples' bounds: the input itself.
  const double zero[3] = { 0.0, 0.0, 1e-3 };
  scene.View(zero, 1.0);
  scene.Render();
  EXPECT_EQ(scene.Mapper->GetLastLevel(), 0);

  // A new input drops the levels of the old one: cells of 0.84 pixels give level 1.
  scene.Mapper->SetInputData(sphereAt(128));
  scene.View(d, 200.0, true);
  const auto second = scene.Render();
  EXPECT_EQ(scene.Mapper->GetLastLevel(), 1);
  EXPECT_GT(Psnr(second, full), 25.0);

  // A volume is coarsened by the same rule: the ball's cells at 0.27 pixels (parallel scale
  // 300) give level 3 (2.13 pixels), with the picture of the input's samples.
  Scene volume(Ball());
  volume.View(d, 200.0, true);
  volume.Renderer->GetActiveCamera()->SetParallelScale(300.0);
  const auto volumeCoarse = volume.Render();
  EXPECT_EQ(volume.Mapper->GetLastLevel(), 3);
  EXPECT_GT(volume.Mapper->GetLastSamplesSplatted(), 0);
  volume.Mapper->LevelOfDetailOff();
  const auto volumeFull = volume.Render();
  EXPECT_EQ(volume.Mapper->GetLastLevel(), 0);
  EXPECT_GT(Psnr(volumeCoarse, volumeFull), 30.0);
  EXPECT_NEAR(Coverage(volumeCoarse), Coverage(volumeFull), 0.1 * Coverage(volumeFull));
  EXPECT_TRUE(AllFinite(volumeCoarse));
}

// A volume's coarse level classifies before it averages: the one-voxel shell, whose scalars
// averaged over a coarse cell of 4^3 voxels (level 2) fall far under the transfer function's
// threshold (opacity 0 below 60), covers as much of the image at level 2 as at full
// resolution, in the same colours; after an edit of the transfer functions the coarse level
// follows it.
TEST(SplatMapperStability, VolumeLevelOfDetailClassifiesBeforeAveraging)
{
  auto ob = Shell();
  vtkNew<vtkColorTransferFunction> color;
  color->AddRGBPoint(0.0, 1.0, 1.0, 1.0);
  color->AddRGBPoint(100.0, 1.0, 0.6, 0.2);
  vtkNew<vtkPiecewiseFunction> opacity;
  opacity->AddPoint(60.0, 0.0);
  opacity->AddPoint(100.0, 0.5);
  auto setUp = [&](Scene& scene) {
    scene.Property->SetColor(color);
    scene.Property->SetScalarOpacity(opacity);
    const double d[3] = { 0.3, 0.5, 0.81 };
    scene.View(d, 200.0, true);
    // 160 pixels over 2 x 130 units: cells of 0.62 pixels, level 2 (2.46 pixels).
    scene.Renderer->GetActiveCamera()->SetParallelScale(130.0);
  };
  Scene scene(ob);
  setUp(scene);
  const auto coarse = scene.Render();
  ASSERT_EQ(scene.Mapper->GetLastLevel(), 2);
  scene.Mapper->LevelOfDetailOff();
  const auto full = scene.Render();
  ASSERT_EQ(scene.Mapper->GetLastLevel(), 0);
  ASSERT_GT(Coverage(full), 0.005);
  // (Averaged scalars leave nothing: coverage 0, PSNR 21 dB. The coarse level covers about a
  // fifth more: its extinction, spread over larger cells, saturates less where the shell is
  // seen edge-on.)
  EXPECT_NEAR(Coverage(coarse), Coverage(full), 0.25 * Coverage(full));
  EXPECT_GT(Psnr(coarse, full), 30.0);
  EXPECT_TRUE(AllFinite(coarse));

  // An edit: the shell transparent, then back; the coarse level follows each.
  scene.Mapper->LevelOfDetailOn();
  opacity->RemoveAllPoints();
  opacity->AddPoint(0.0, 0.0);
  opacity->AddPoint(100.0, 0.0);
  const auto hidden = scene.Render();
  EXPECT_EQ(scene.Mapper->GetLastLevel(), 2);
  EXPECT_EQ(Coverage(hidden), 0.0);
  opacity->RemoveAllPoints();
  opacity->AddPoint(60.0, 0.0);
  opacity->AddPoint(100.0, 0.5);
  const auto again = scene.Render();
  EXPECT_EQ(again, coarse);

  // The same image on one thread, the level built afresh there.
  std::vector<float> one;
  vtkSMPTools::LocalScope(vtkSMPTools::Config{ 1 }, [&]() {
    Scene single(ob);
    setUp(single);
    one = single.Render();
    EXPECT_EQ(single.Mapper->GetLastLevel(), 2);
  });
  EXPECT_EQ(one, coarse);
}

namespace
{
/// Two bricks side by side (x < 16 and x >= 16 of a 32 x 16 x 16 grid of spacing 1): scalar
/// 0 in the first, 100 in the second, and the step's central-difference gradient magnitude
/// (50) on the two layers that meet at it.
vtkSmartPointer<vtkOBuffer> Step()
{
  vtkNew<vtkOBufferBuilder> builder;
  const double origin[3] = { 0, 0, 0 };
  const double spacing[3] = { 1, 1, 1 };
  const int dims[3] = { 32, 16, 16 };
  builder->SetGrid(origin, spacing, dims, 3, 8);
  vtkNew<vtkFloatArray> scalars;
  scalars->SetName("Scalars");
  vtkNew<vtkFloatArray> gradient;
  gradient->SetName("GradientMagnitude");
  for (int k = 0; k < 16; ++k)
  {
    for (int j = 0; j < 16; ++j)
    {
      for (int i = 0; i < 32; ++i)
      {
        const int ijk[3] = { i, j, k };
        const double zero[3] = { 0, 0, 0 };
        const vtkIdType id = builder->InsertNextSample(ijk, zero);
        scalars->InsertValue(id, i < 16 ? 0.0f : 100.0f);
        gradient->InsertValue(id, i == 15 || i == 16 ? 50.0f : 0.0f);
      }
    }
  }
  builder->GetSampleData()->SetScalars(scalars);
  builder->GetSampleData()->AddArray(gradient);
  auto ob = vtkSmartPointer<vtkOBuffer>::New();
  EXPECT_TRUE(builder->Finalize(ob));
  return ob;
}

struct StepView
{
  std::vector<float> Image;
  vtkIdType BricksTransparent;
};

/// The step drawn with opacity 0.8 on scalars [lo, hi] only, seen from the side of the
/// first brick; the gradient array used or not, and transparent bricks skipped or not.
/// Opacity 0.8 on scalars [lo, hi] only.
void Band(vtkPiecewiseFunction* f, double lo, double hi)
{
  f->RemoveAllPoints();
  f->AddPoint(-100.0, 0.0);
  f->AddPoint(lo - 0.01, 0.0);
  f->AddPoint(lo, 0.8);
  f->AddPoint(hi, 0.8);
  f->AddPoint(hi + 0.01, 0.0);
  f->AddPoint(200.0, 0.0);
}

/// The step seen from the side of its first brick.
void LookAtStep(Scene& scene)
{
  vtkCamera* c = scene.Renderer->GetActiveCamera();
  c->SetFocalPoint(16, 8, 8);
  c->SetPosition(-40, 8, 8);
  c->SetViewUp(0, 0, 1);
  scene.Renderer->ResetCameraClippingRange();
}

StepView DrawStep(vtkOBuffer* ob, double lo, double hi, bool gradient, bool skip)
{
  Scene scene(ob);
  vtkNew<vtkPiecewiseFunction> opacity;
  Band(opacity, lo, hi);
  scene.Property->SetScalarOpacity(opacity);
  scene.Mapper->SetGradientMagnitudeArrayName(gradient ? "GradientMagnitude" : nullptr);
  scene.Mapper->SetSkipTransparentBricks(skip);
  LookAtStep(scene);
  StepView view;
  view.Image = scene.Render();
  view.BricksTransparent = scene.Mapper->GetLastBricksTransparent();
  return view;
}
} // namespace

// The classification leaves a brick by its scalar range, gradient and the transfer function's
// zero entries, without classifying its samples. A sample is classified by the average over
// its scalar -+ half its gradient across the cell, so the step's layer in the brick of scalar
// 0 (reaching [-25, 25]) takes the opacity of [10, 20] although no scalar is in it: its brick
// must not be left (and the one of scalar 100, reaching [75, 125], must). Controls: without
// the gradient that layer, and with the band at [40, 60] both bricks, are transparent.
TEST(SplatMapperStability, TransparentBricksAreFoundFromTheirRanges)
{
  vtkSmartPointer<vtkOBuffer> ob = Step();
  ASSERT_EQ(ob->GetNumberOfBricks(), 2);
  const StepView band = DrawStep(ob, 10.0, 20.0, true, true);
  EXPECT_EQ(band.BricksTransparent, 1);
  EXPECT_GT(Coverage(band.Image), 0.05);
  const StepView walked = DrawStep(ob, 10.0, 20.0, true, false);
  EXPECT_EQ(walked.BricksTransparent, 0);
  EXPECT_GT(Psnr(band.Image, walked.Image), 60.0);
  const StepView pointwise = DrawStep(ob, 10.0, 20.0, false, true);
  EXPECT_EQ(pointwise.BricksTransparent, 2);
  EXPECT_EQ(Coverage(pointwise.Image), 0.0);
  const StepView between = DrawStep(ob, 40.0, 60.0, true, true);
  EXPECT_EQ(between.BricksTransparent, 2);
  EXPECT_EQ(Coverage(between.Image), 0.0);
  const StepView between_walked = DrawStep(ob, 40.0, 60.0, true, false);
  EXPECT_EQ(Coverage(between_walked.Image), 0.0);
}

// An edit of the transfer function reclassifies to what a fresh mapper gets, and so does a
// change of the gradient array's name. With brick
// skipping on, the records of the bricks it leaves keep their old colour and opacity (the
// renderer never reads them); turning skipping off must classify those too, or the brick that
// the first function showed would still show.
TEST(SplatMapperStability, EditsAndSkippingSwitchesClassifyAsAFreshMapper)
{
  vtkSmartPointer<vtkOBuffer> ob = Step();
  Scene edited(ob);
  LookAtStep(edited);
  vtkNew<vtkPiecewiseFunction> opacity;
  Band(opacity, 90.0, 100.0); // the brick of scalar 100 only
  edited.Property->SetScalarOpacity(opacity);
  const std::vector<float> first = edited.Render();
  EXPECT_EQ(edited.Mapper->GetLastBricksTransparent(), 1);
  Band(opacity, 10.0, 20.0); // the other brick only (through its gradient)
  const std::vector<float> second = edited.Render();
  EXPECT_EQ(edited.Mapper->GetLastBricksTransparent(), 1);
  edited.Mapper->SkipTransparentBricksOff();
  const std::vector<float> walked = edited.Render();

  Scene fresh(ob);
  LookAtStep(fresh);
  vtkNew<vtkPiecewiseFunction> direct;
  Band(direct, 10.0, 20.0);
  fresh.Property->SetScalarOpacity(direct);
  const std::vector<float> expected = fresh.Render();
  EXPECT_GT(Coverage(first), 0.05);
  EXPECT_GT(Coverage(expected), 0.05);
  EXPECT_LT(Psnr(first, expected), 40.0); // the two functions show different layers
  EXPECT_GT(Psnr(second, expected), 60.0);
  EXPECT_GT(Psnr(walked, expected), 60.0);
  // Without the gradient the layer that shows through it is gone: a change of the array
  // names prepares the input again.
  edited.Mapper->SetGradientMagnitudeArrayName(nullptr);
  EXPECT_EQ(Coverage(edited.Render()), 0.0);
}

// Maximum intensity projection: the projected cells tile the image without holes, zoomed in
// along an axis (where every layer projects onto the same lattice) and along a diagonal, and
// a pixel shows the largest scalar of the cells its ray crosses, computed here from the
// density itself.
TEST(SplatMapperStability, MaximumIntensityCoversEveryPixelWithTheLargestScalar)
{
  auto ob = Ball();
  Scene scene(ob);
  vtkNew<vtkColorTransferFunction> grey;
  grey->AddRGBPoint(0.0, 0, 0, 0);
  grey->AddRGBPoint(3.0, 1, 1, 1);
  vtkNew<vtkPiecewiseFunction> opaque;
  opaque->AddPoint(-1.0, 1.0);
  opaque->AddPoint(4.0, 1.0);
  scene.Property->SetColor(grey);
  scene.Property->SetScalarOpacity(opaque);
  scene.Mapper->SetBlendModeToMaximumIntensity();
  const int w = 160;
  // Along +z, parallel, 6 units across: a cell is about 27 pixels wide.
  const double alongZ[3] = { 0, 0, 1 };
  scene.View(alongZ, 120.0, true);
  scene.Renderer->GetActiveCamera()->SetParallelScale(3.0);
  const auto image = scene.Render();
  ASSERT_TRUE(AllFinite(image));
  EXPECT_EQ(Coverage(image), 1.0) << "a pixel inside the ball took no cell";
  // Pixel (px, py) looks down the column of grid points nearest its centre.
  const double pixel = 6.0 / w;
  for (int p : { 10, 93, 150 })
  {
    const double x = (p + 0.5 - 0.5 * w) * pixel, y = (60 + 0.5 - 0.5 * w) * pixel;
    const double gx = std::floor(x) + 0.5, gy = std::floor(y) + 0.5; // grid points at k + 1/2
    double largest = -1e300;
    for (int k = 0; k < 48; ++k)
    {
      const double g[3] = { gx, gy, -23.5 + k };
      const double r = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
      if (r <= 20.0)
      {
        const double blob =
          std::exp(-((g[0] - 8) * (g[0] - 8) + g[1] * g[1] + g[2] * g[2]) / 30.0);
        largest = std::max(largest, 1.0 - r / 20.0 + 2.0 * blob);
      }
    }
    // Grey = scalar / 3, opacity 1; the 4096-entry table and 8-bit colour round.
    EXPECT_NEAR(image[static_cast<size_t>(4 * (60 * w + p))], largest / 3.0, 0.006) << p;
  }
  // Along a diagonal, in perspective, zoomed into the ball's middle.
  const double s = 1.0 / std::sqrt(3.0);
  const double diagonal[3] = { s, s, s };
  scene.View(diagonal, 120.0);
  scene.Renderer->GetActiveCamera()->Zoom(8.0);
  scene.Renderer->ResetCameraClippingRange();
  const auto zoomed = scene.Render();
  ASSERT_TRUE(AllFinite(zoomed));
  EXPECT_EQ(Coverage(zoomed), 1.0);
  // The camera inside the ball, near plane at the samples: the cells around the eye project
  // larger than the footprint's limit (64 pixels), but every ray crosses smaller ones.
  scene.View(diagonal, 0.5);
  scene.Renderer->GetActiveCamera()->SetClippingRange(1e-3, 500);
  const auto inside = scene.Render();
  ASSERT_TRUE(AllFinite(inside));
  EXPECT_EQ(Coverage(inside), 1.0);
}

// A blend mode the mapper does not implement (minimum intensity) is said so once per frame and
// drawn as composite, pixel for pixel.
TEST(SplatMapperStability, UnsupportedBlendModeWarnsAndComposites)
{
  auto ob = Ball();
  Scene scene(ob);
  const double d[3] = { 0.3, 0.4, 0.866 };
  scene.View(d, 120.0);
  const auto composite = scene.Render();
  vtkNew<obuffer_test::ErrorObserver> observer;
  observer->Watch(scene.Mapper);
  scene.Mapper->SetBlendModeToMinimumIntensity();
  const auto minimum = scene.Render();
  EXPECT_EQ(observer->Errors, 0);
  EXPECT_EQ(observer->Warnings, 1);
  EXPECT_NE(observer->LastWarning.find("composite"), std::string::npos) << observer->LastWarning;
  EXPECT_EQ(minimum, composite);
}
