// SPDX-License-Identifier: BSD-3-Clause
/**
 * BenchmarkHybridRendering: vtkOBufferVolumeMapper against VTK's renderers on the same scenes,
 * in the same process (issue "Hybrid splatting"). Prints one JSON document to stdout.
 *
 * Every case renders 512^2 frames (no multisampling) over an orbit of --views views (default
 * 12: azimuth steps of 360/views about the view-up of the start view, the camera of
 * TestSplatMapperReferences), after one warm-up orbit, and reports the median and the minimum
 * frame time. A frame is vtkRenderWindow::Render() followed by WaitForCompletion(), so the GPU
 * ray caster's frames are finished when the clock stops. The image error of a method is the
 * PSNR of its first view against the case's reference (named in the JSON), RGB, 8 bits;
 * --images DIR writes those first views as DIR/<case>_<method>.png.
 *
 * Cases (numbers as in the issue):
 *  1 ct:           the cranium CT alone (256x256x108 int16, air dropped by the opacity
 *                  function at conversion). Ours; vtkFixedPointVolumeRayCastMapper at its
 *                  default sample distance (1 voxel) and at 0.25 (its quality setting, the
 *                  reference); vtkGPUVolumeRayCastMapper (default sample distance).
 *  2 ct_bone:      the CT and its bone surface (399,757 triangles) merged, the bone opaque.
 *                  Ours; FixedPoint + the bone as a vtkPolyDataMapper actor (reference: the
 *                  same at sample distance 0.25).
 *  3 ct_bone_translucent: the same with the bone at opacity 0.3. Ours; the GPU ray caster with
 *                  dual depth peeling for volumes and the bone as a translucent actor (reference).
 *  4 surface:      a surface-only O-buffer of about 1M samples (stanford-bunny.obj subdivided
 *                  twice, 1,111,216 triangles, uniform at 512^3, 8 bits). Ours;
 *                  vtkPointGaussianMapper on the decoded sample positions (splat radius = our
 *                  disk, opaque).
 *  5 lut:          lookup-table warping on and off, on case 1 and case 4.
 *  6 skipping:     the whole CT converted (no voxel dropped), a transfer function whose opacity
 *                  is zero below the 90th percentile of the voxel values (90 % transparent);
 *                  in turns: every skip of the mapper on (transparent bricks, the view
 *                  frustum, early termination with the bricks behind opaque tiles), every skip
 *                  off, and transparent-brick skipping or early termination alone off.
 *  7 transfer_function_edit: the whole CT (no voxel dropped, as a ParaView user converts it
 *                  before editing the transfer function), the functions of case 1; each view
 *                  rendered once right after an edit of the opacity function (a node's value
 *                  moved by 0.01) and once without. Ours and vtkFixedPointVolumeRayCastMapper
 *                  (default sample distance), each in turns; "paired_ratio" is the median over
 *                  the views of edited / unedited frame, the cost of an edit.
 *  8 ct_far:       the CT of case 1 from afar (zoom 0.5: cells of about half a pixel): ours
 *                  with its level of detail (the default) and at full resolution, in turns;
 *                  FixedPoint (default sample distance) on the same views.
 *  9 mip:          maximum intensity projection of the whole CT (no voxel dropped), a grey
 *                  ramp (the functions of TestSplatMapperReferences' case e). Ours;
 *                  FixedPoint at its default sample distance and at 0.25 (the reference); the
 *                  GPU ray caster (default sample distance).
 */
#include "vtkActor.h"
#include "vtkCamera.h"
#include "vtkImageData.h"
#include "vtkLinearSubdivisionFilter.h"
#include "vtkMergeOBuffers.h"
#include "vtkNew.h"
#include "vtkOBJReader.h"
#include "vtkOBuffer.h"
#include "vtkImageDataToOBuffer.h"
#include "vtkOBufferToPolyData.h"
#include "vtkOBufferVolumeMapper.h"
#include "vtkPNGWriter.h"
#include "vtkPointData.h"
#include "vtkPiecewiseFunction.h"
#include "vtkPointGaussianMapper.h"
#include "vtkPolyDataToOBuffer.h"
#include "vtkProperty.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkSMPTools.h"
#include "vtkSmartPointer.h"
#include "vtkTriangleFilter.h"
#include "vtkUnsignedCharArray.h"
#include "vtkVersion.h"
#include "vtkVolumeProperty.h"

#include "OBufferCraniumScene.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <iostream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace
{
int Size = 512;
int Views = 12;

using obuffer_scene::Cranium;
using obuffer_scene::CtFunctions;
using obuffer_scene::SurfaceFunctions;

vtkSmartPointer<vtkPolyData> Bone()
{
  return obuffer_scene::CraniumSurface("bone");
}

double Seconds(std::chrono::steady_clock::time_point start)
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

/// One renderer in its own window, the camera of TestSplatMapperReferences, an orbit.
struct Scene
{
  vtkNew<vtkRenderWindow> Window;
  vtkNew<vtkRenderer> Renderer;
  double Bounds[6];
  double Zoom = 1.3; // of the camera after ResetCamera: the scene fills most of the frame
  Scene(const double bounds[6], bool depthPeeling)
  {
    std::copy(bounds, bounds + 6, this->Bounds);
    this->Window->SetSize(Size, Size);
    this->Window->SetMultiSamples(0);
    this->Window->SetOffScreenRendering(1);
    this->Window->AddRenderer(this->Renderer);
    this->Renderer->SetBackground(0, 0, 0);
    if (depthPeeling)
    {
      obuffer_scene::UseDualDepthPeeling(this->Renderer, this->Window);
    }
  }
  void View(int view)
  {
    this->Renderer->ResetCamera(this->Bounds);
    vtkCamera* c = this->Renderer->GetActiveCamera();
    c->SetPosition(0, 0, 1);
    c->SetFocalPoint(0, 0, 0);
    c->SetViewUp(0, 1, 0);
    this->Renderer->ResetCamera(this->Bounds);
    c->Elevation(-70);
    c->Azimuth(30);
    c->OrthogonalizeViewUp();
    c->Azimuth(view * 360.0 / Views);
    c->OrthogonalizeViewUp();
    this->Renderer->ResetCamera(this->Bounds);
    c->Zoom(this->Zoom);
  }
  vtkSmartPointer<vtkUnsignedCharArray> Pixels() { return obuffer_scene::Pixels(this->Window); }
};

using obuffer_scene::Psnr;

struct Timing
{
  std::string Method;
  double Median = 0, Min = 0;
  std::vector<double> Frames;
  std::vector<double> SplatFrames; // ours: the part of each frame spent splatting
  vtkSmartPointer<vtkUnsignedCharArray> FirstView;
  double PsnrToReference = -1; // < 0: not measured
  std::string Extra;           // more JSON members, each ", \"k\": v"
};

double Median(std::vector<double> values)
{
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

/// The median and minimum of the frames, printed.
void Summarize(Timing& t)
{
  t.Median = Median(t.Frames);
  t.Min = *std::min_element(t.Frames.begin(), t.Frames.end());
  std::cerr << "  " << t.Method << ": median " << t.Median << " s";
  if (!t.SplatFrames.empty())
  {
    std::cerr << " (splatting " << Median(t.SplatFrames) << " s)";
  }
  std::cerr << "\n";
}

std::string Stats(vtkOBufferVolumeMapper* m)
{
  std::ostringstream o;
  o << ", \"level\": " << m->GetLastLevel() << ", \"bricks\": " << m->GetLastNumberOfBricks()
    << ", \"bricks_transparent\": " << m->GetLastBricksTransparent()
    << ", \"bricks_culled\": " << m->GetLastBricksCulled()
    << ", \"bricks_occluded\": " << m->GetLastBricksOccluded()
    << ", \"rows_skipped\": " << m->GetLastRowsSkipped()
    << ", \"samples_warped\": " << m->GetLastSamplesWarped()
    << ", \"samples_splatted\": " << m->GetLastSamplesSplatted()
    << ", \"strip_handovers\": " << m->GetLastStripHandovers();
  return o.str();
}

/// One way of rendering a scene, timed: its method's name, and what sets the scene up for it
/// (nothing: as it is).
using State = std::pair<std::string, std::function<void()>>;

/**
 * A warm-up orbit, then the timed one, each view rendered once per state in turn, so that the
 * VM's drift (frame times move by up to 1.5x within minutes) falls on every state alike; the
 * first view's image of each state kept. With `ours`, the splatting part of each frame and the
 * mapper's statistics of the last view too.
 */
std::vector<Timing> OrbitInTurns(
  Scene& scene, const std::vector<State>& states, vtkOBufferVolumeMapper* ours)
{
  std::vector<Timing> t(states.size());
  for (size_t s = 0; s < states.size(); ++s)
  {
    t[s].Method = states[s].first;
  }
  for (int pass = 0; pass < 2; ++pass)
  {
    for (int v = 0; v < Views; ++v)
    {
      for (size_t s = 0; s < states.size(); ++s)
      {
        if (states[s].second)
        {
          states[s].second();
        }
        scene.View(v);
        const auto start = std::chrono::steady_clock::now();
        scene.Window->Render();
        scene.Window->WaitForCompletion();
        const double frame = Seconds(start);
        if (pass == 0)
        {
          if (v == 0)
          {
            t[s].FirstView = scene.Pixels();
          }
          continue;
        }
        t[s].Frames.push_back(frame);
        if (ours)
        {
          t[s].SplatFrames.push_back(ours->GetLastSplatTime());
          if (v == Views - 1)
          {
            t[s].Extra = Stats(ours);
          }
        }
      }
    }
  }
  for (Timing& timing : t)
  {
    Summarize(timing);
  }
  return t;
}

/// A warm-up orbit, then the timed one; the first view's image kept.
Timing Orbit(const std::string& method, Scene& scene, vtkOBufferVolumeMapper* ours = nullptr)
{
  return OrbitInTurns(scene, { State(method, nullptr) }, ours).front();
}

std::string Json(const Timing& t)
{
  std::ostringstream o;
  o << "{\"method\": \"" << t.Method << "\", \"median_s\": " << t.Median
    << ", \"min_s\": " << t.Min << ", \"frames_s\": [";
  for (size_t i = 0; i < t.Frames.size(); ++i)
  {
    o << (i ? ", " : "") << t.Frames[i];
  }
  o << "]";
  if (!t.SplatFrames.empty())
  {
    std::vector<double> sorted = t.SplatFrames;
    std::sort(sorted.begin(), sorted.end());
    o << ", \"median_splat_s\": " << sorted[sorted.size() / 2];
  }
  if (t.PsnrToReference >= 0)
  {
    o << ", \"psnr_db\": " << t.PsnrToReference;
  }
  o << t.Extra << "}";
  return o.str();
}

struct Case
{
  Case(std::string name, std::string reference, std::string note)
    : Name(std::move(name)), Reference(std::move(reference)), Note(std::move(note))
  {
  }
  std::string Name, Reference, Note;
  vtkIdType Samples = 0;
  std::vector<Timing> Methods;
};

/// Adds "paired_ratio" to `a`: the median over the views of a's frame over b's, for two
/// timings of OrbitInTurns.
void AddPairedRatio(Timing& a, const Timing& b)
{
  std::vector<double> ratios;
  for (size_t v = 0; v < a.Frames.size() && v < b.Frames.size(); ++v)
  {
    ratios.push_back(a.Frames[v] / b.Frames[v]);
  }
  std::ostringstream ratio;
  ratio << ", \"paired_ratio\": " << Median(ratios);
  a.Extra += ratio.str();
}

std::string Json(const Case& c)
{
  std::ostringstream o;
  o << "    {\"case\": \"" << c.Name << "\", \"reference\": \"" << c.Reference
    << "\", \"samples\": " << c.Samples << ", \"note\": \"" << c.Note << "\", \"methods\": [\n";
  for (size_t i = 0; i < c.Methods.size(); ++i)
  {
    o << "      " << Json(c.Methods[i]) << (i + 1 < c.Methods.size() ? ",\n" : "\n");
  }
  o << "    ]}";
  return o.str();
}

vtkSmartPointer<vtkOBuffer> VolumeOBuffer(vtkImageData* ct, vtkPiecewiseFunction* dropBy)
{
  vtkNew<vtkImageDataToOBuffer> convert;
  convert->SetInputData(ct);
  convert->SetOpacityFunction(dropBy);
  convert->Update();
  auto ob = vtkSmartPointer<vtkOBuffer>::New();
  ob->ShallowCopy(convert->GetOutput());
  return ob;
}

/// Our mapper on an O-buffer in its own scene; surfaces: the components drawn as surfaces.
struct Ours
{
  Scene View;
  vtkSmartPointer<vtkOBufferVolumeMapper> Mapper;
  Ours(const double bounds[6], vtkDataSet* ob, vtkVolumeProperty* property,
    std::initializer_list<int> surfaces)
    : View(bounds, false)
    , Mapper(obuffer_scene::AddSplats(this->View.Renderer, ob, property, surfaces))
  {
  }
  Timing Run(const std::string& method) { return Orbit(method, this->View, this->Mapper); }
  /// States of the mapper timed in turns (OrbitInTurns); each timing after the first carries
  /// "paired_ratio", the median over the views of it / the first. The first state is left set.
  std::vector<Timing> InTurns(const std::vector<State>& states)
  {
    std::vector<Timing> t = OrbitInTurns(this->View, states, this->Mapper);
    for (size_t k = 1; k < t.size(); ++k)
    {
      AddPairedRatio(t[k], t[0]);
    }
    if (states.front().second)
    {
      states.front().second();
    }
    return t;
  }
  /// One switch of the mapper timed on and off in turns; left on.
  std::pair<Timing, Timing> InTurns(const std::string& onMethod, const std::string& offMethod,
    const std::function<void(bool)>& set)
  {
    std::vector<Timing> t = this->InTurns(
      { State(onMethod, [&]() { set(true); }), State(offMethod, [&]() { set(false); }) });
    return { t[0], t[1] };
  }
};
} // namespace

/// The first view of every method, the image its PSNR is of, as <case>_<method>.png in
/// `directory` (which must exist).
void WriteFirstViews(const std::vector<Case>& cases, const std::string& directory)
{
  for (const Case& c : cases)
  {
    for (const Timing& t : c.Methods)
    {
      if (!t.FirstView)
      {
        continue;
      }
      vtkNew<vtkImageData> image;
      image->SetDimensions(Size, Size, 1);
      image->GetPointData()->SetScalars(t.FirstView);
      vtkNew<vtkPNGWriter> writer;
      writer->SetInputData(image);
      writer->SetFileName((directory + "/" + c.Name + "_" + t.Method + ".png").c_str());
      writer->Write();
    }
  }
}

int main(int argc, char* argv[])
{
  std::string only, images;
  for (int i = 1; i < argc; ++i)
  {
    if (!std::strcmp(argv[i], "--views") && i + 1 < argc)
    {
      Views = std::max(1, std::atoi(argv[++i]));
    }
    else if (!std::strcmp(argv[i], "--size") && i + 1 < argc)
    {
      Size = std::max(16, std::atoi(argv[++i]));
    }
    else if (!std::strcmp(argv[i], "--cases") && i + 1 < argc)
    {
      only = std::string(",") + argv[++i] + ",";
    }
    else if (!std::strcmp(argv[i], "--images") && i + 1 < argc)
    {
      images = argv[++i];
    }
    else
    {
      std::cerr << "usage: " << argv[0]
                << " [--views n] [--size pixels] [--cases 1,2,...] [--images directory]\n";
      return 2;
    }
  }
  auto wanted = [&](int n)
  { return only.empty() || only.find("," + std::to_string(n) + ",") != std::string::npos; };

  std::vector<Case> cases;
  auto ct = Cranium();
  double bounds[6];
  ct->GetBounds(bounds);
  vtkNew<vtkVolumeProperty> ctProperty;
  CtFunctions(ctProperty, 0);
  std::cerr << "converting the CT\n";
  auto start = std::chrono::steady_clock::now();
  auto ctObuffer = VolumeOBuffer(ct, ctProperty->GetScalarOpacity(0));
  const double ctConversion = Seconds(start);

  auto fixedPoint = [&](Scene& scene, double sampleDistance) {
    obuffer_scene::AddFixedPoint(scene.Renderer, ct, ctProperty, sampleDistance);
  };
  auto gpu = [&](Scene& scene)
  { obuffer_scene::AddGpuRayCaster(scene.Renderer, ct, ctProperty, 0.0); };

  Timing lutCtOn, lutCtOff;
  if (wanted(1) || wanted(5))
  {
    std::cerr << "case 1: CT alone\n";
    Case c{ "ct", "fixed_point_sd0.25", "cranium CT 256x256x108, air dropped at conversion" };
    c.Samples = ctObuffer->GetNumberOfSamples();
    Scene reference(bounds, false);
    fixedPoint(reference, 0.25);
    Timing ref = Orbit("fixed_point_sd0.25", reference);
    Scene fp(bounds, false);
    fixedPoint(fp, 1.0);
    Timing fpTiming = Orbit("fixed_point", fp);
    Scene g(bounds, false);
    gpu(g);
    Timing gTiming = Orbit("gpu_ray_cast", g);
    Ours ours(bounds, ctObuffer, ctProperty, {});
    auto lut = ours.InTurns("obuffer_splats", "obuffer_splats_no_lut",
      [&](bool on) { ours.Mapper->SetUseLookupTableWarping(on); });
    Timing o = lut.first;
    lutCtOn = lut.first;
    lutCtOff = lut.second;
    for (Timing* t : { &ref, &fpTiming, &gTiming, &o })
    {
      t->PsnrToReference = Psnr(t->FirstView, ref.FirstView);
    }
    // The PSNR against FixedPoint at its default sample distance too (the timed peer).
    std::ostringstream extra;
    extra << ", \"psnr_to_fixed_point_db\": " << Psnr(o.FirstView, fpTiming.FirstView)
          << ", \"conversion_s\": " << ctConversion;
    o.Extra += extra.str();
    c.Methods = { o, fpTiming, ref, gTiming };
    if (wanted(1))
    {
      cases.push_back(c);
    }
  }

  if (wanted(2) || wanted(3))
  {
    auto bone = Bone();
    vtkNew<vtkMergeOBuffers> merge;
    merge->AddInputData(ctObuffer);
    merge->AddInputData(bone); // converted onto the CT's grid on the way
    start = std::chrono::steady_clock::now();
    merge->Update();
    const double mergeSeconds = Seconds(start);
    vtkOBuffer* merged = vtkOBuffer::SafeDownCast(merge->GetOutput());
    auto boneActor = [&](Scene& scene, double opacity) {
      obuffer_scene::AddActor(scene.Renderer, bone, 0.95, 0.92, 0.85, opacity, true);
    };
    for (int n : { 2, 3 })
    {
      if (!wanted(n))
      {
        continue;
      }
      const double alpha = n == 2 ? 1.0 : 0.3;
      std::cerr << "case " << n << ": CT + bone surface, opacity " << alpha << "\n";
      Case c{ n == 2 ? "ct_bone" : "ct_bone_translucent",
        n == 2 ? "fixed_point_sd0.25_actor" : "gpu_ray_cast_depth_peeling",
        "CT + bone surface (399,757 triangles) merged, bone unshaded" };
      c.Samples = merged->GetNumberOfSamples();
      vtkNew<vtkVolumeProperty> property;
      CtFunctions(property, 0);
      SurfaceFunctions(property, 1, 0.95, 0.92, 0.85, alpha);
      Ours ours(bounds, merged, property, { 1 });
      Timing o = ours.Run("obuffer_splats");
      o.Extra += ", \"merge_s\": " + std::to_string(mergeSeconds);
      if (n == 2)
      {
        Scene reference(bounds, false);
        fixedPoint(reference, 0.25);
        boneActor(reference, 1.0);
        Timing ref = Orbit("fixed_point_sd0.25_actor", reference);
        Scene fp(bounds, false);
        fixedPoint(fp, 1.0);
        boneActor(fp, 1.0);
        Timing f = Orbit("fixed_point_actor", fp);
        for (Timing* t : { &ref, &f, &o })
        {
          t->PsnrToReference = Psnr(t->FirstView, ref.FirstView);
        }
        c.Methods = { o, f, ref };
      }
      else
      {
        Scene reference(bounds, true);
        gpu(reference);
        boneActor(reference, alpha);
        Timing ref = Orbit("gpu_ray_cast_depth_peeling", reference);
        for (Timing* t : { &ref, &o })
        {
          t->PsnrToReference = Psnr(t->FirstView, ref.FirstView);
        }
        c.Methods = { o, ref };
      }
      cases.push_back(c);
    }
  }

  Timing lutSurfaceOn, lutSurfaceOff;
  if (wanted(4) || wanted(5))
  {
    std::cerr << "case 4: surface-only O-buffer\n";
    vtkNew<vtkOBJReader> reader;
    reader->SetFileName(OBUFFER_DATA_DIR "/meshes/stanford-bunny.obj");
    vtkNew<vtkTriangleFilter> triangles;
    triangles->SetInputConnection(reader->GetOutputPort());
    vtkNew<vtkLinearSubdivisionFilter> subdivide;
    subdivide->SetInputConnection(triangles->GetOutputPort());
    subdivide->SetNumberOfSubdivisions(2);
    vtkNew<vtkPolyDataToOBuffer> convert;
    convert->SetInputConnection(subdivide->GetOutputPort());
    convert->SetResolution(512);
    convert->SetBitsPerAxis(8);
    convert->Update();
    vtkOBuffer* surface = convert->GetOutput();
    double sb[6];
    surface->GetBounds(sb);
    Case c{ "surface", "", "stanford-bunny.obj subdivided twice, uniform 512^3, 8 bits" };
    c.Samples = surface->GetNumberOfSamples();
    vtkNew<vtkVolumeProperty> property;
    SurfaceFunctions(property, 0, 0.9, 0.8, 0.6, 1.0);
    property->ShadeOn();
    Ours ours(sb, surface, property, { 0 });
    // The level of detail (on by default) against every sample; the image of the level
    // rendered is compared with the full-resolution one.
    auto lod = ours.InTurns("obuffer_splats", "obuffer_splats_full_resolution",
      [&](bool on) { ours.Mapper->SetLevelOfDetail(on); });
    Timing o = lod.first;
    Timing full = lod.second;
    o.PsnrToReference = Psnr(o.FirstView, full.FirstView);
    // The lookup tables against the full transform, on every sample.
    ours.Mapper->LevelOfDetailOff();
    auto lut = ours.InTurns("obuffer_splats_lut", "obuffer_splats_no_lut",
      [&](bool on) { ours.Mapper->SetUseLookupTableWarping(on); });
    ours.Mapper->LevelOfDetailOn();
    lutSurfaceOn = lut.first;
    lutSurfaceOff = lut.second;

    vtkNew<vtkOBufferToPolyData> decode;
    decode->SetInputData(surface);
    decode->Update();
    Scene pg(sb, false);
    vtkNew<vtkPointGaussianMapper> gaussian;
    gaussian->SetInputData(decode->GetOutput());
    gaussian->EmissiveOff();
    gaussian->ScalarVisibilityOff();
    gaussian->SetScaleFactor(0.75 * surface->GetSpacing()[0]);
    gaussian->SetSplatShaderCode(nullptr); // the default Gaussian splat
    vtkNew<vtkActor> actor;
    actor->SetMapper(gaussian);
    actor->GetProperty()->SetColor(0.9, 0.8, 0.6);
    pg.Renderer->AddActor(actor);
    Timing p = Orbit("point_gaussian", pg);
    c.Methods = { o, full, p };
    if (wanted(4))
    {
      cases.push_back(c);
    }
  }

  if (wanted(5))
  {
    Case c{ "lut", "", "lookup-table warping on and off, on cases 1 and 4" };
    lutCtOn.Method = "ct_lut_on";
    lutCtOff.Method = "ct_lut_off";
    lutSurfaceOn.Method = "surface_lut_on";
    lutSurfaceOff.Method = "surface_lut_off";
    c.Methods = { lutCtOn, lutCtOff, lutSurfaceOn, lutSurfaceOff };
    cases.push_back(c);
  }

  if (wanted(6))
  {
    std::cerr << "case 6: brick skipping, 90 % transparent\n";
    // The 90th percentile of the voxel values: opacity is zero below it.
    vtkDataArray* s = ct->GetPointData()->GetScalars();
    std::vector<double> values(s->GetNumberOfTuples());
    for (vtkIdType i = 0; i < s->GetNumberOfTuples(); ++i)
    {
      values[i] = s->GetComponent(i, 0);
    }
    const size_t k = values.size() * 9 / 10;
    std::nth_element(values.begin(), values.begin() + k, values.end());
    const double p90 = values[k];
    vtkNew<vtkVolumeProperty> property;
    CtFunctions(property, 0);
    vtkNew<vtkPiecewiseFunction> opacity;
    opacity->AddPoint(p90 - 1e-3, 0.0);
    opacity->AddPoint(p90, 0.05);
    opacity->AddPoint(std::max(p90 + 1, 400.0), 0.6);
    opacity->AddPoint(std::max(p90 + 2, 2000.0), 0.9);
    property->SetScalarOpacity(0, opacity);
    vtkIdType transparent = 0;
    for (vtkIdType i = 0; i < s->GetNumberOfTuples(); ++i)
    {
      transparent += opacity->GetValue(s->GetComponent(i, 0)) <= 0.0;
    }
    auto all = VolumeOBuffer(ct, nullptr);
    Case c{ "skipping", "", "whole CT (no voxel dropped), opacity 0 below the 90th percentile" };
    c.Samples = all->GetNumberOfSamples();
    std::ostringstream note;
    note << c.Note << " (" << p90 << "): " << 100.0 * transparent / s->GetNumberOfTuples()
         << " % of the voxels transparent";
    c.Note = note.str();
    Ours ours(bounds, all, property, {});
    // Item 4's three skips (transparent bricks, the frustum, opaque pixels and the bricks
    // behind them) all on, all off, and each of the two that act in this orbit off alone.
    vtkOBufferVolumeMapper* mapper = ours.Mapper;
    auto skips = [mapper](bool bricks, bool frustum, bool opaque) {
      return [=]() {
        mapper->SetSkipTransparentBricks(bricks);
        mapper->SetCullOutsideFrustum(frustum);
        mapper->SetEarlyTermination(opaque);
      };
    };
    c.Methods = ours.InTurns({ State("skipping_on", skips(true, true, true)),
      State("skipping_off", skips(false, false, false)),
      State("transparent_bricks_off", skips(false, true, true)),
      State("early_termination_off", skips(true, true, false)) });
    cases.push_back(c);
  }

  if (wanted(7))
  {
    std::cerr << "case 7: a frame after a transfer-function edit, whole CT\n";
    auto all = VolumeOBuffer(ct, nullptr);
    Case c{ "transfer_function_edit", "",
      "whole CT (no voxel dropped), functions of case 1; a node of the opacity moved by 0.01 "
      "before the edited frame" };
    c.Samples = all->GetNumberOfSamples();
    // An edit: the opacity function's node at 400 (0.6) moved up or back by 0.01.
    auto editor = [](vtkVolumeProperty* property) {
      return [property, up = false]() mutable {
        vtkPiecewiseFunction* f = property->GetScalarOpacity(0);
        double node[4];
        f->GetNodeValue(3, node);
        up = !up;
        node[1] = up ? 0.61 : 0.6;
        f->SetNodeValue(3, node);
      };
    };
    auto editedInTurns = [&](Scene& scene, vtkVolumeProperty* property, const std::string& name,
                           vtkOBufferVolumeMapper* mapper) {
      std::vector<Timing> t = OrbitInTurns(
        scene, { State(name + "_edited", editor(property)), State(name, nullptr) }, mapper);
      AddPairedRatio(t[0], t[1]);
      return t;
    };
    vtkNew<vtkVolumeProperty> ours;
    CtFunctions(ours, 0);
    Scene splats(bounds, false);
    auto mapper = obuffer_scene::AddSplats(splats.Renderer, all, ours, {});
    std::vector<Timing> o = editedInTurns(splats, ours, "obuffer_splats", mapper);
    vtkNew<vtkVolumeProperty> theirs;
    CtFunctions(theirs, 0);
    Scene fp(bounds, false);
    obuffer_scene::AddFixedPoint(fp.Renderer, ct, theirs, 1.0);
    std::vector<Timing> f = editedInTurns(fp, theirs, "fixed_point", nullptr);
    c.Methods = { o[0], o[1], f[0], f[1] };
    cases.push_back(c);
  }

  if (wanted(8))
  {
    std::cerr << "case 8: the CT from afar, level of detail\n";
    Case c{ "ct_far", "obuffer_splats_full_resolution",
      "cranium CT of case 1 at zoom 0.5 (cells about 0.5 pixels); the level of detail (volume "
      "samples classified, then combined) against every sample" };
    c.Samples = ctObuffer->GetNumberOfSamples();
    Ours ours(bounds, ctObuffer, ctProperty, {});
    ours.View.Zoom = 0.5;
    auto lod = ours.InTurns("obuffer_splats", "obuffer_splats_full_resolution",
      [&](bool on) { ours.Mapper->SetLevelOfDetail(on); });
    Scene fp(bounds, false);
    fp.Zoom = 0.5;
    fixedPoint(fp, 1.0);
    Timing fpTiming = Orbit("fixed_point", fp);
    lod.first.PsnrToReference = Psnr(lod.first.FirstView, lod.second.FirstView);
    for (Timing* t : { &lod.first, &lod.second })
    {
      std::ostringstream extra;
      extra << ", \"psnr_to_fixed_point_db\": " << Psnr(t->FirstView, fpTiming.FirstView);
      t->Extra += extra.str();
    }
    c.Methods = { lod.first, lod.second, fpTiming };
    cases.push_back(c);
  }

  if (wanted(9))
  {
    std::cerr << "case 9: maximum intensity projection, whole CT\n";
    vtkNew<vtkVolumeProperty> property;
    obuffer_scene::MipFunctions(property);
    auto all = VolumeOBuffer(ct, nullptr);
    Case c{ "mip", "fixed_point_sd0.25", "whole CT (no voxel dropped), grey ramp, blend mode "
                                         "maximum intensity" };
    c.Samples = all->GetNumberOfSamples();
    const int mip = vtkVolumeMapper::MAXIMUM_INTENSITY_BLEND;
    Scene reference(bounds, false);
    obuffer_scene::AddFixedPoint(reference.Renderer, ct, property, 0.25, mip);
    Timing ref = Orbit("fixed_point_sd0.25", reference);
    Scene fp(bounds, false);
    obuffer_scene::AddFixedPoint(fp.Renderer, ct, property, 1.0, mip);
    Timing fpTiming = Orbit("fixed_point", fp);
    Scene g(bounds, false);
    obuffer_scene::AddGpuRayCaster(g.Renderer, ct, property, 0.0, mip);
    Timing gTiming = Orbit("gpu_ray_cast", g);
    Ours ours(bounds, all, property, {});
    ours.Mapper->SetBlendModeToMaximumIntensity();
    Timing o = ours.Run("obuffer_splats");
    for (Timing* t : { &ref, &fpTiming, &gTiming, &o })
    {
      t->PsnrToReference = Psnr(t->FirstView, ref.FirstView);
    }
    std::ostringstream extra;
    extra << ", \"psnr_to_fixed_point_db\": " << Psnr(o.FirstView, fpTiming.FirstView);
    o.Extra += extra.str();
    c.Methods = { o, fpTiming, ref, gTiming };
    cases.push_back(c);
  }

  std::cout << "{\n  \"benchmark\": \"hybrid_rendering\",\n  \"vtk\": \""
            << vtkVersion::GetVTKVersion() << "\",\n  \"smp_backend\": \""
            << vtkSMPTools::GetBackend()
            << "\",\n  \"threads\": " << vtkSMPTools::GetEstimatedNumberOfThreads()
            << ",\n  \"size\": " << Size << ",\n  \"views\": " << Views << ",\n  \"cases\": [\n";
  for (size_t i = 0; i < cases.size(); ++i)
  {
    std::cout << Json(cases[i]) << (i + 1 < cases.size() ? ",\n" : "\n");
  }
  std::cout << "  ]\n}\n";
  if (!images.empty())
  {
    WriteFirstViews(cases, images);
  }
  return 0;
}
