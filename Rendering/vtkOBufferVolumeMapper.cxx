// SPDX-License-Identifier: BSD-3-Clause
#include "vtkOBufferVolumeMapper.h"

#include "OBufferBulkAllocator.h"
#include "OBufferImageDisplay.h"
#include "OBufferSplatRenderer.h"
#include "vtkCoarsenOBuffer.h"
#include "vtkCamera.h"
#include "vtkArrayDispatch.h"
#include "vtkColorTransferFunction.h"
#include "vtkDataArrayRange.h"
#include "vtkDataArray.h"
#include "vtkFloatArray.h"
#include "vtkIdTypeArray.h"
#include "vtkInformation.h"
#include "vtkMatrix4x4.h"
#include "vtkOBuffer.h"
#include "vtkObjectFactory.h"
#include "vtkPiecewiseFunction.h"
#include "vtkPointData.h"
#include "vtkPropCollection.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkSmartPointer.h"
#include "vtkSMPTools.h"
#include "vtkTypeInt64Array.h"
#include "vtkUnsignedCharArray.h"
#include "vtkUnsignedShortArray.h"
#include "vtkVolume.h"
#include "vtkVolumeProperty.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <limits>
#include <cmath>
#include <new>
#include <string>
#include <vector>

vtkStandardNewMacro(vtkOBufferVolumeMapper);

namespace
{
constexpr int MaximumComponents = 4;
constexpr int TableSize = 4096;

/// The length a volume sample's opacity is corrected for: the cube root of its cell's volume
/// (the splatting kernel integrates to the square of it; see OBufferSplatRenderer.cxx).
double CellLength(vtkOBuffer* ob)
{
  const double* spacing = ob->GetSpacing();
  return std::cbrt(spacing[0] * spacing[1] * (ob->GetDimension() == 3 ? spacing[2] : 1.0));
}

/// Calls work(valueOf), valueOf(i) the first component of tuple i of `array` as a double, read
/// through the array's own type (vtkArrayDispatch) where it is one of VTK's usual ones, not
/// a virtual call each; a null array: 0 for every tuple.
template <typename Work>
void WithValues(vtkDataArray* array, Work&& work)
{
  if (!array)
  {
    work([](vtkIdType) { return 0.0; });
    return;
  }
  if (!vtkArrayDispatch::Dispatch::Execute(array, [&](auto* typed) {
        const auto values = vtk::DataArrayValueRange(typed);
        const vtkIdType components = typed->GetNumberOfComponents();
        work([&](vtkIdType i) { return static_cast<double>(values[i * components]); });
      }))
  {
    work([&](vtkIdType i) { return array->GetComponent(i, 0); });
  }
}
} // namespace

/// One level of the hierarchy the mapper renders from: the input O-buffer (level 0), or the
/// input coarsened by vtkCoarsenOBuffer (level L: cells 2^L times larger), with what the
/// renderer reads of it.
struct vtkOBufferVolumeMapper::Level
{
  vtkSmartPointer<vtkOBuffer> OBuffer;
  vtkDataArray* Scalars = nullptr; // null: every sample's scalar is 0
  vtkDataArray* Source = nullptr;
  vtkDataArray* Gradient = nullptr; // scalar gradient magnitude per world unit, optional
  // Per sample: component (as the material), normal (when the input has "Normals"), and
  // from the classification colour and opacity (0: transparent).
  // Bulk memory, each record constructed by the thread that fills it.
  obuffer::BulkArray<obuffer::SplatSample> Samples;
  bool Normals = false;
  // Per component: the classification tables span the scalar range of its samples
  // (TableSize entries, entry (s - TableShift) * TableScale + 0.5 for scalar s).
  double TableShift[MaximumComponents], TableScale[MaximumComponents];
  // Per sample, its table entries: K at its scalar, [Low, High] across its cell (a volume
  // sample stands for the scalars s -+ |grad s| cell / 2; Low = High = K without a gradient);
  // K = NoScalar where the scalar is not finite. They do not depend on the transfer
  // functions, so that classifying after an edit of those only looks the tables up.
  struct TableKeys
  {
    std::uint16_t K = 0, Low = 0, High = 0;
  };
  static constexpr std::uint16_t NoScalar = 0xFFFF;
  obuffer::BulkArray<TableKeys> Keys;
  // Per brick and component (index b * MaximumComponents + c): the entries its samples reach,
  // at their scalars [K0, K1] and across their cells [Low, High] (empty: none), and whether
  // a scalar is not finite; a brick the transfer functions make transparent over these is
  // left without looking at its samples.
  struct BrickKeys
  {
    int K0 = TableSize, K1 = -1, Low = TableSize, High = -1;
    bool NonFinite = false;
  };
  std::vector<BrickKeys> BrickRanges;
  // The samples that are not transparent, per brick (see obuffer::SplatInput); a brick
  // without any is transparent.
  std::vector<std::int64_t> VisibleEnds;
  obuffer::BulkVector<std::uint32_t> VisibleOffsets;
  vtkMTimeType ClassifiedTime = 0;
  vtkVolumeProperty* ClassifiedProperty = nullptr;
  bool ClassifiedSurface[MaximumComponents] = { false, false, false, false };
  // Whether the records of transparent bricks were classified too (they are only when the
  // renderer visits such bricks, with SkipTransparentBricks off; otherwise left as they were).
  bool ClassifiedEveryBrick = false;
  obuffer::SplatMaterial Materials[MaximumComponents];
  // Maximum intensity projection, from the classification: per volume component, premultiplied
  // RGBA per table entry (the opacity as given: a maximum is not accumulated over a length),
  // which the materials point to; per brick, the largest scalar that may show
  // (obuffer::SplatInput::BrickMaximum).
  std::vector<float> IntensityColors[MaximumComponents];
  std::vector<float> BrickMaximum;
  int MaterialsUsed = 1; // 1 + the largest material index of a sample
  // How many times Classify has run on this level.
  std::uint64_t Classifications = 0;
  // A coarse level: the input (level 0), and the input's samples that went into each of its
  // samples (vtkCoarsenOBuffer's map, inverted: sample j's are Children[ChildStart[j] ..
  // ChildStart[j + 1])). Its volume samples take the colour and opacity combined from theirs,
  // classified at the input's resolution (Classify), and FineClassifications says from which
  // of the input's classifications.
  Level* Fine = nullptr;
  std::vector<vtkIdType> ChildStart;
  obuffer::BulkVector<vtkIdType> Children;
  std::uint64_t FineClassifications = 0;
};

struct vtkOBufferVolumeMapper::Internals
{
  vtkMTimeType InputTime = 0;
  std::string SourceArray, GradientArray; // the array names the levels were prepared with
  // [0]: the input; [L]: built when a frame first needs it (null until then), dropped with the
  // input.
  std::vector<std::unique_ptr<Level>> Levels;

  std::vector<float> Image;
  std::vector<float> Depth;
  int ImageSize[2] = { 0, 0 };
  obuffer::ImageDisplay Display;
};

vtkOBufferVolumeMapper::vtkOBufferVolumeMapper()
  : Internal(new Internals)
{
  this->SetSourceArrayName("SourceId");
  this->SetGradientMagnitudeArrayName("GradientMagnitude");
}

vtkOBufferVolumeMapper::~vtkOBufferVolumeMapper()
{
  this->SetSourceArrayName(nullptr);
  this->SetGradientMagnitudeArrayName(nullptr);
}

int vtkOBufferVolumeMapper::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkPolyData");
  return 1;
}

void vtkOBufferVolumeMapper::SetInputData(vtkDataSet* input)
{
  this->SetInputDataInternal(0, input);
}

void vtkOBufferVolumeMapper::SetSurfaceComponent(int component, bool surface)
{
  if (component < 0 || component >= MaximumComponents)
  {
    vtkErrorMacro("Component " << component << " is not in 0..3.");
    return;
  }
  if (this->SurfaceComponent[component] != surface)
  {
    this->SurfaceComponent[component] = surface;
    this->Modified();
  }
}

bool vtkOBufferVolumeMapper::GetSurfaceComponent(int component) const
{
  return component >= 0 && component < MaximumComponents && this->SurfaceComponent[component];
}

const float* vtkOBufferVolumeMapper::GetLastImage(int size[2]) const
{
  size[0] = this->Internal->ImageSize[0];
  size[1] = this->Internal->ImageSize[1];
  return this->Internal->Image.empty() ? nullptr : this->Internal->Image.data();
}

bool vtkOBufferVolumeMapper::UpdateInput()
{
  Internals& internal = *this->Internal;
  vtkPolyData* data = vtkPolyData::SafeDownCast(this->GetInputDataObject(0, 0));
  if (!data)
  {
    vtkErrorMacro("No input O-buffer.");
    return false;
  }
  const std::string source = this->SourceArrayName ? this->SourceArrayName : "";
  const std::string gradient =
    this->GradientMagnitudeArrayName ? this->GradientMagnitudeArrayName : "";
  if (data->GetMTime() <= internal.InputTime && !internal.Levels.empty() &&
    internal.Levels[0]->OBuffer->GetNumberOfSamples() > 0 && source == internal.SourceArray &&
    gradient == internal.GradientArray)
  {
    return true;
  }
  internal.Levels.clear();
  std::unique_ptr<Level> level(new Level);
  level->OBuffer = vtkSmartPointer<vtkOBuffer>::New();
  std::string why;
  if (!level->OBuffer->Adopt(data, &why))
  {
    vtkErrorMacro("The input is not an O-buffer: " << why);
    return false;
  }
  this->PrepareLevel(*level);
  internal.Levels.push_back(std::move(level));
  internal.InputTime = data->GetMTime();
  internal.SourceArray = source;
  internal.GradientArray = gradient;
  return true;
}

void vtkOBufferVolumeMapper::PrepareLevel(Level& in)
{
  vtkOBuffer* ob = in.OBuffer;
  // Without point scalars (a surface or point cloud converted without arrays) every sample
  // has scalar 0: it takes its component's colour and opacity at 0 (Solid Color in ParaView).
  in.Scalars = ob->GetPointData()->GetScalars();
  in.Source = this->SourceArrayName ? ob->GetPointData()->GetArray(this->SourceArrayName) : nullptr;
  in.Gradient = this->GradientMagnitudeArrayName && *this->GradientMagnitudeArrayName
    ? ob->GetPointData()->GetArray(this->GradientMagnitudeArrayName)
    : nullptr;
  const vtkIdType n = ob->GetNumberOfSamples();
  in.Samples =
    obuffer::MakeBulkArray<obuffer::SplatSample>(static_cast<size_t>(std::max<vtkIdType>(n, 1)));
  vtkDataArray* source = in.Source;
  vtkDataArray* normals = ob->GetPointData()->GetNormals();
  if (normals && normals->GetNumberOfComponents() != 3)
  {
    normals = nullptr;
  }
  in.Normals = normals != nullptr;
  // The renderer sizes its per-material work (surface layers, the surfaces-only shortcut) by
  // the materials the samples use, not by all four.
  std::atomic<int> largestMaterial(0);
  // Normals are read through a float pointer where they are floats (the converters write
  // them so), a virtual call each otherwise.
  vtkFloatArray* floatNormals = vtkFloatArray::FastDownCast(normals);
  auto normalOf = [&](vtkIdType i, int c) {
    return floatNormals ? static_cast<double>(floatNormals->GetPointer(0)[3 * i + c])
                        : normals->GetComponent(i, c);
  };
  WithValues(source, [&](auto sourceOf) {
    vtkSMPTools::For(0, n, [&](vtkIdType b, vtkIdType e) {
      int largest = 0;
      for (vtkIdType i = b; i < e; ++i)
      {
        obuffer::SplatSample& sample =
          *new (&in.Samples[static_cast<size_t>(i)]) obuffer::SplatSample();
        if (source)
        {
          const double s = sourceOf(i);
          sample.Material = static_cast<std::uint8_t>(std::max(0.0, std::min(3.0, s)));
          largest = std::max(largest, static_cast<int>(sample.Material));
        }
        for (int c = 0; normals && c < 3; ++c)
        {
          const double v = normalOf(i, c);
          const double unit = std::isfinite(v) ? std::max(-1.0, std::min(1.0, v)) : 0.0;
          // Rounded half away from zero, as std::lround, without its call.
          const double scaled = unit * obuffer::SplatSample::NormalScale;
          sample.Normal[c] =
            static_cast<std::int16_t>(scaled >= 0.0 ? scaled + 0.5 : scaled - 0.5);
        }
      }
      int seen = largestMaterial.load();
      while (largest > seen && !largestMaterial.compare_exchange_weak(seen, largest))
      {
      }
    });
  });
  in.MaterialsUsed = 1 + largestMaterial.load();
  // The scalar range of each component (per brick, then reduced), which the tables span.
  const vtkIdType nb = ob->GetNumberOfBricks();
  const vtkIdType* starts = ob->GetBrickStartsArray()->GetPointer(0);
  std::vector<double> brickRange(static_cast<size_t>(nb * MaximumComponents * 2)); // (b 4 + c) 2
  WithValues(in.Scalars, [&](auto scalarOf) {
    vtkSMPTools::For(0, nb, [&](vtkIdType b0, vtkIdType b1) {
      for (vtkIdType b = b0; b < b1; ++b)
      {
        double* r = brickRange.data() + b * MaximumComponents * 2;
        for (int c = 0; c < MaximumComponents; ++c)
        {
          r[2 * c] = VTK_DOUBLE_MAX;
          r[2 * c + 1] = -VTK_DOUBLE_MAX;
        }
        for (vtkIdType i = starts[b]; i < starts[b + 1]; ++i)
        {
          const int c = in.Samples[static_cast<size_t>(i)].Material;
          const double v = scalarOf(i);
          if (std::isfinite(v))
          {
            r[2 * c] = std::min(r[2 * c], v);
            r[2 * c + 1] = std::max(r[2 * c + 1], v);
          }
        }
      }
    });
  });
  for (int c = 0; c < MaximumComponents; ++c)
  {
    double lo = VTK_DOUBLE_MAX, hi = -VTK_DOUBLE_MAX;
    for (vtkIdType b = 0; b < nb; ++b)
    {
      lo = std::min(lo, brickRange[static_cast<size_t>((b * MaximumComponents + c) * 2)]);
      hi = std::max(hi, brickRange[static_cast<size_t>((b * MaximumComponents + c) * 2 + 1)]);
    }
    if (!(lo <= hi))
    {
      lo = 0.0;
      hi = 1.0;
    }
    if (hi == lo)
    {
      hi = lo + 1.0;
    }
    in.TableShift[c] = lo;
    in.TableScale[c] = (TableSize - 1) / (hi - lo);
  }
  // Each sample's table entries, and the entries each brick's samples reach.
  const double cell = CellLength(ob);
  in.Keys = obuffer::MakeBulkArray<Level::TableKeys>(static_cast<size_t>(std::max<vtkIdType>(n, 1)));
  in.BrickRanges.assign(static_cast<size_t>(nb * MaximumComponents), Level::BrickKeys());
  vtkDataArray* gradient = in.Gradient;
  vtkFloatArray* floatGradient = vtkFloatArray::FastDownCast(gradient);
  const vtkIdType gradientComponents = gradient ? gradient->GetNumberOfComponents() : 1;
  WithValues(in.Scalars, [&](auto scalarOf) {
    vtkSMPTools::For(0, nb, [&](vtkIdType b0, vtkIdType b1) {
      for (vtkIdType b = b0; b < b1; ++b)
      {
        Level::BrickKeys* r = in.BrickRanges.data() + b * MaximumComponents;
        for (vtkIdType i = starts[b]; i < starts[b + 1]; ++i)
        {
          const int c = in.Samples[static_cast<size_t>(i)].Material;
          Level::BrickKeys& range = r[c];
          Level::TableKeys& key = *new (&in.Keys[static_cast<size_t>(i)]) Level::TableKeys();
          const double v = scalarOf(i);
          if (!std::isfinite(v))
          {
            key.K = key.Low = key.High = Level::NoScalar;
            in.Samples[static_cast<size_t>(i)].Intensity = obuffer::SplatSample::NoIntensity;
            range.NonFinite = true;
            continue;
          }
          auto entry = [&](double x) {
            return static_cast<int>(std::max(0.0,
              std::min(static_cast<double>(TableSize - 1),
                (x - in.TableShift[c]) * in.TableScale[c] + 0.5)));
          };
          const int k = entry(v);
          const double g = floatGradient
            ? floatGradient->GetValue(i * gradientComponents)
            : (gradient ? gradient->GetComponent(i, 0) : 0.0);
          int low = entry(v - 0.5 * g * cell), high = entry(v + 0.5 * g * cell);
          if (!(std::isfinite(g) && high > low))
          {
            low = high = k;
          }
          key.K = static_cast<std::uint16_t>(k);
          in.Samples[static_cast<size_t>(i)].Intensity = key.K;
          key.Low = static_cast<std::uint16_t>(low);
          key.High = static_cast<std::uint16_t>(high);
          range.K0 = std::min(range.K0, k);
          range.K1 = std::max(range.K1, k);
          range.Low = std::min(range.Low, low);
          range.High = std::max(range.High, high);
        }
      }
    });
  });
  in.ClassifiedTime = 0; // classify again
}

void vtkOBufferVolumeMapper::Classify(Level& in, vtkVolumeProperty* property, bool everyBrick)
{
  vtkMTimeType time = property->GetMTime();
  for (int c = 0; c < MaximumComponents; ++c)
  {
    time = std::max(time, property->GetRGBTransferFunction(c)->GetMTime());
    time = std::max(time, property->GetScalarOpacity(c)->GetMTime());
  }
  bool sameSurfaces = true;
  for (int c = 0; c < MaximumComponents; ++c)
  {
    sameSurfaces = sameSurfaces && in.ClassifiedSurface[c] == this->SurfaceComponent[c];
  }
  // A coarse level with volume samples combines the input's classified records, of every
  // brick (so the input's transparent bricks are classified too), and lists its own visible
  // samples from the combination (not from its bricks' scalar ranges).
  const bool combine = in.Fine &&
    std::any_of(this->SurfaceComponent, this->SurfaceComponent + in.MaterialsUsed,
      [](bool surface) { return !surface; });
  if (combine)
  {
    this->Classify(*in.Fine, property, true);
    everyBrick = true;
  }
  if (in.ClassifiedProperty == property && time <= in.ClassifiedTime && in.ClassifiedTime > 0 &&
    sameSurfaces && (in.ClassifiedEveryBrick || !everyBrick) &&
    (!combine || in.FineClassifications == in.Fine->Classifications))
  {
    return;
  }
  vtkOBuffer* ob = in.OBuffer;
  const double cell = CellLength(ob);
  // Per component, over its scalar range: colour (8 bits, as the records keep it), and the
  // opacity for a sample's length with its prefix sums (averages over a range of entries)
  // and prefix counts of entries above 0 (whether a range is transparent).
  std::vector<std::uint8_t> colorTable[MaximumComponents];
  std::vector<double> opacitySum[MaximumComponents];
  std::vector<int> opaqueCount[MaximumComponents];
  bool across[MaximumComponents]; // whether samples take the average across their cells
  int zero[MaximumComponents];    // the entry of scalar 0
  for (int c = 0; c < MaximumComponents; ++c)
  {
    const double lo = in.TableShift[c], hi = lo + (TableSize - 1) / in.TableScale[c];
    std::vector<double> rgb(3 * TableSize), alpha(TableSize);
    property->GetRGBTransferFunction(c)->GetTable(lo, hi, TableSize, rgb.data());
    property->GetScalarOpacity(c)->GetTable(lo, hi, TableSize, alpha.data());
    colorTable[c].resize(3 * TableSize);
    for (size_t k = 0; k < rgb.size(); ++k)
    {
      colorTable[c][k] =
        static_cast<std::uint8_t>(std::lround(255.0 * std::max(0.0, std::min(1.0, rgb[k]))));
    }
    // Volumes: the opacity is per unit distance; a sample stands for a cell of thickness
    // `cell`. Surfaces: the opacity as given.
    const double exponent = this->SurfaceComponent[c]
      ? 1.0
      : cell / std::max(1e-12, property->GetScalarOpacityUnitDistance(c));
    opacitySum[c].assign(TableSize + 1, 0.0);
    opaqueCount[c].assign(TableSize + 1, 0);
    for (int k = 0; k < TableSize; ++k)
    {
      const double given = std::max(0.0, std::min(1.0, alpha[k]));
      const double a = exponent == 1.0 ? given : 1.0 - std::pow(1.0 - given, exponent);
      const size_t u = static_cast<size_t>(k);
      opacitySum[c][u + 1] = opacitySum[c][u] + a;
      opaqueCount[c][u + 1] = opaqueCount[c][u] + (a > 0.0);
    }
    across[c] = !this->SurfaceComponent[c];
    zero[c] = static_cast<int>(std::max(0.0,
      std::min(static_cast<double>(TableSize - 1), -lo * in.TableScale[c] + 0.5)));
    obuffer::SplatMaterial& m = in.Materials[c];
    m.Surface = this->SurfaceComponent[c];
    m.Shade = property->GetShade(c) != 0 && in.Normals;
    m.Ambient = property->GetAmbient(c);
    m.Diffuse = property->GetDiffuse(c);
    m.Specular = property->GetSpecular(c);
    m.SpecularPower = property->GetSpecularPower(c);
    in.ClassifiedSurface[c] = this->SurfaceComponent[c];
    std::vector<float>& intensity = in.IntensityColors[c];
    intensity.clear();
    m.IntensityColors = nullptr;
    if (this->SurfaceComponent[c])
    {
      continue;
    }
    intensity.resize(4 * TableSize);
    for (int k = 0; k < TableSize; ++k)
    {
      const double a = std::max(0.0, std::min(1.0, alpha[static_cast<size_t>(k)]));
      for (int j = 0; j < 3; ++j)
      {
        intensity[static_cast<size_t>(4 * k + j)] = static_cast<float>(
          a * std::max(0.0, std::min(1.0, rgb[static_cast<size_t>(3 * k + j)])));
      }
      intensity[static_cast<size_t>(4 * k + 3)] = static_cast<float>(a);
    }
    m.IntensityFloor = -1;
    while (m.IntensityFloor + 1 < TableSize &&
      !(alpha[static_cast<size_t>(m.IntensityFloor + 1)] > 0.0))
    {
      ++m.IntensityFloor;
    }
    m.IntensityShift = lo;
    m.IntensityStep = 1.0 / in.TableScale[c];
    m.IntensityColors = intensity.data();
    m.IntensityEntries = TableSize;
  }
  // Each brick's largest scalar above the floors, from its samples' table entries.
  in.BrickMaximum.assign(static_cast<size_t>(ob->GetNumberOfBricks()),
    -std::numeric_limits<float>::infinity());
  for (size_t b = 0; b < in.BrickMaximum.size(); ++b)
  {
    for (int c = 0; c < MaximumComponents; ++c)
    {
      const obuffer::SplatMaterial& m = in.Materials[c];
      const int k = in.BrickRanges[b * MaximumComponents + static_cast<size_t>(c)].K1;
      if (m.IntensityColors && k > m.IntensityFloor)
      {
        in.BrickMaximum[b] = std::max(in.BrickMaximum[b],
          static_cast<float>(m.IntensityShift + k * m.IntensityStep));
      }
    }
  }
  std::vector<double> inverseCount(TableSize);
  for (int d = 0; d < TableSize; ++d)
  {
    inverseCount[static_cast<size_t>(d)] = 1.0 / (d + 1);
  }
  // Whether no sample of brick b can take an opacity above 0, from the entries it reaches
  // alone (and a surface's non-finite scalars, drawn at 0).
  auto transparentBrick = [&](vtkIdType b) {
    for (int c = 0; c < in.MaterialsUsed; ++c)
    {
      const Level::BrickKeys& r = in.BrickRanges[static_cast<size_t>(b * MaximumComponents + c)];
      const int lo = across[c] ? r.Low : r.K0, hi = across[c] ? r.High : r.K1;
      if (lo <= hi &&
        opaqueCount[c][static_cast<size_t>(hi + 1)] != opaqueCount[c][static_cast<size_t>(lo)])
      {
        return false;
      }
      if (r.NonFinite && this->SurfaceComponent[c] &&
        opaqueCount[c][static_cast<size_t>(zero[c] + 1)] != opaqueCount[c][static_cast<size_t>(zero[c])])
      {
        return false;
      }
    }
    return true;
  };
  // A combined volume sample: the input's samples of its coarse cell, with their opacities a
  // for the input's cell length h, are an extinction of -ln(1 - a) / h each over their cells;
  // spread over the N input cells of the coarse cell (empty ones are air) and taken over its
  // length H, that gives 1 - prod(1 - a)^(H / (h N)). Colours and normals are the
  // opacity-weighted means.
  const double exponent = combine
    ? CellLength(ob) /
      (CellLength(in.Fine->OBuffer) *
        std::pow(ob->GetSpacing()[0] / in.Fine->OBuffer->GetSpacing()[0], ob->GetDimension()))
    : 1.0;
  auto combined = [&](vtkIdType j, obuffer::SplatSample& sample) {
    double transmitted = 1.0, weight = 0.0, rgb[3] = { 0, 0, 0 }, normal[3] = { 0, 0, 0 };
    for (vtkIdType k = in.ChildStart[static_cast<size_t>(j)];
         k < in.ChildStart[static_cast<size_t>(j) + 1]; ++k)
    {
      const obuffer::SplatSample& child =
        in.Fine->Samples[static_cast<size_t>(in.Children[static_cast<size_t>(k)])];
      const double a = child.Opacity;
      if (!(a > 0.0))
      {
        continue;
      }
      transmitted *= 1.0 - a;
      weight += a;
      for (int c = 0; c < 3; ++c)
      {
        rgb[c] += a * child.Color[c];
        normal[c] += a * child.Normal[c];
      }
    }
    if (!(weight > 0.0))
    {
      sample.Opacity = 0.0f;
      return;
    }
    sample.Opacity = static_cast<float>(1.0 - std::pow(transmitted, exponent));
    const double length =
      std::sqrt(normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]);
    for (int c = 0; c < 3; ++c)
    {
      sample.Color[c] = static_cast<std::uint8_t>(std::lround(rgb[c] / weight));
      if (length > 0.0)
      {
        sample.Normal[c] = static_cast<std::int16_t>(
          std::lround(normal[c] / length * obuffer::SplatSample::NormalScale));
      }
    }
  };
  // One pass per brick: each sample's colour and opacity from its table entries (or combined),
  // and the brick's list of the samples that are not transparent, in the list's place at the
  // brick's start (see SplatInput).
  const vtkIdType nb = ob->GetNumberOfBricks();
  const vtkIdType* starts = ob->GetBrickStartsArray()->GetPointer(0);
  in.VisibleEnds.resize(static_cast<size_t>(nb));
  in.VisibleOffsets.resize(static_cast<size_t>(ob->GetNumberOfSamples()));
  vtkSMPTools::For(0, nb, [&](vtkIdType b0, vtkIdType b1) {
    for (vtkIdType b = b0; b < b1; ++b)
    {
      std::int64_t visible = starts[b];
      if (!combine && transparentBrick(b))
      {
        for (vtkIdType i = starts[b]; everyBrick && i < starts[b + 1]; ++i)
        {
          in.Samples[static_cast<size_t>(i)].Opacity = 0.0f;
        }
        in.VisibleEnds[static_cast<size_t>(b)] = visible;
        continue;
      }
      for (vtkIdType i = starts[b]; i < starts[b + 1]; ++i)
      {
        obuffer::SplatSample& sample = in.Samples[static_cast<size_t>(i)];
        const int c = sample.Material;
        const Level::TableKeys key = in.Keys[static_cast<size_t>(i)];
        int k = key.K, low = key.Low, high = key.High;
        if (combine && !this->SurfaceComponent[c])
        {
          combined(i, sample);
        }
        else if (key.K == Level::NoScalar && !this->SurfaceComponent[c])
        {
          sample.Opacity = 0.0f; // a volume sample without a value is empty
        }
        else
        {
          if (key.K == Level::NoScalar)
          {
            // A surface merged without the scalar array (vtkMergeOBuffers fills NaN) is drawn
            // at scalar 0 of its component's functions.
            k = low = high = zero[c];
          }
          else if (!across[c])
          {
            low = high = k;
          }
          // The average over the entries across the cell: what the cell covers, averaged
          // across it, which keeps sharp transfer functions from terracing into slices.
          const double* sum = opacitySum[c].data();
          sample.Opacity = static_cast<float>(
            (sum[high + 1] - sum[low]) * inverseCount[static_cast<size_t>(high - low)]);
          const std::uint8_t* rgb = colorTable[c].data() + 3 * k;
          sample.Color[0] = rgb[0];
          sample.Color[1] = rgb[1];
          sample.Color[2] = rgb[2];
        }
        if (sample.Opacity > 0.0f)
        {
          in.VisibleOffsets[static_cast<size_t>(visible++)] =
            static_cast<std::uint32_t>(i - starts[b]);
        }
      }
      in.VisibleEnds[static_cast<size_t>(b)] = visible;
    }
  });
  in.ClassifiedProperty = property;
  in.ClassifiedTime = time;
  in.ClassifiedEveryBrick = everyBrick;
  in.FineClassifications = combine ? in.Fine->Classifications : 0;
  ++in.Classifications;
}

vtkOBufferVolumeMapper::Level& vtkOBufferVolumeMapper::LevelFor(const obuffer::SplatCamera& view)
{
  Internals& internal = *this->Internal;
  Level& fine = *internal.Levels[0];
  this->LastLevel = 0;
  if (!this->LevelOfDetail || fine.OBuffer->GetNumberOfSamples() == 0 ||
    this->BlendMode == vtkVolumeMapper::MAXIMUM_INTENSITY_BLEND)
  {
    return fine;
  }
  // The projected size of an input cell where it is largest: at the corner of the samples'
  // bounds nearest to the eye (clip w is affine, so its minimum over the box is at a corner).
  double bounds[6];
  fine.OBuffer->GetBounds(bounds);
  const double* m = view.WorldToClip;
  double wmin = VTK_DOUBLE_MAX;
  for (int k = 0; k < 8; ++k)
  {
    const double x = bounds[k & 1], y = bounds[2 + ((k >> 1) & 1)], z = bounds[4 + (k >> 2)];
    wmin = std::min(wmin, m[12] * x + m[13] * y + m[14] * z + m[15]);
  }
  if (!(wmin > 0.0))
  {
    return fine; // the eye is among the samples or behind some: full resolution
  }
  const double* spacing = fine.OBuffer->GetSpacing();
  const double cell =
    std::max({ spacing[0], spacing[1], fine.OBuffer->GetDimension() == 3 ? spacing[2] : 0.0 });
  const double perUnit =
    std::max(std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]) * 0.5 * view.Width,
      std::sqrt(m[4] * m[4] + m[5] * m[5] + m[6] * m[6]) * 0.5 * view.Height);
  const double pixels = perUnit * cell / wmin;
  int wanted = 0;
  while (wanted < MaximumLevelOfDetail &&
    pixels * std::ldexp(1.0, wanted + 1) <= this->LevelOfDetailCellPixels)
  {
    ++wanted;
  }
  if (wanted == 0)
  {
    return fine;
  }
  if (internal.Levels.size() <= static_cast<size_t>(wanted))
  {
    internal.Levels.resize(static_cast<size_t>(wanted) + 1);
  }
  std::unique_ptr<Level>& coarse = internal.Levels[static_cast<size_t>(wanted)];
  if (!coarse)
  {
    // Each level from the input, not from the level below: one averaging, not a chain.
    vtkNew<vtkCoarsenOBuffer> coarsen;
    coarsen->SetInputData(fine.OBuffer);
    coarsen->SetLevels(wanted);
    coarsen->SetSourceArrayName(this->SourceArrayName);
    coarsen->SetGradientMagnitudeArrayName(this->GradientMagnitudeArrayName);
    coarsen->GenerateFineToCoarseMapOn();
    coarsen->Update();
    coarse.reset(new Level);
    coarse->OBuffer = coarsen->GetOutput();
    this->PrepareLevel(*coarse);
    // The map inverted (a counting sort of the input's samples by their coarse sample), for
    // Classify to combine the volume samples.
    vtkIdTypeArray* map = coarsen->GetFineToCoarseMap();
    const vtkIdType n = coarse->OBuffer->GetNumberOfSamples();
    if (map && n > 0)
    {
      const vtkIdType* to = map->GetPointer(0);
      const vtkIdType fineCount = map->GetNumberOfValues();
      coarse->ChildStart.assign(static_cast<size_t>(n) + 1, 0);
      for (vtkIdType i = 0; i < fineCount; ++i)
      {
        if (to[i] >= 0)
        {
          ++coarse->ChildStart[static_cast<size_t>(to[i]) + 1];
        }
      }
      for (vtkIdType j = 0; j < n; ++j)
      {
        coarse->ChildStart[static_cast<size_t>(j) + 1] +=
          coarse->ChildStart[static_cast<size_t>(j)];
      }
      coarse->Fine = &fine;
      coarse->Children.resize(static_cast<size_t>(coarse->ChildStart.back()));
      std::vector<vtkIdType> next(coarse->ChildStart.begin(), coarse->ChildStart.end() - 1);
      for (vtkIdType i = 0; i < fineCount; ++i)
      {
        if (to[i] >= 0)
        {
          coarse->Children[static_cast<size_t>(next[static_cast<size_t>(to[i])]++)] = i;
        }
      }
    }
  }
  if (coarse->OBuffer->GetNumberOfSamples() == 0)
  {
    return fine; // (the coarsening failed and said why)
  }
  this->LastLevel = wanted;
  return *coarse;
}

void vtkOBufferVolumeMapper::Render(vtkRenderer* renderer, vtkVolume* volume)
{
  Internals& in = *this->Internal;
  this->GetInputAlgorithm()->UpdateWholeExtent();
  if (!this->UpdateInput())
  {
    return;
  }
  vtkVolumeProperty* property = volume->GetProperty();
  if (!property)
  {
    vtkErrorMacro("The volume has no property.");
    return;
  }
  const bool maximum = this->BlendMode == vtkVolumeMapper::MAXIMUM_INTENSITY_BLEND;
  if (this->BlendMode != vtkVolumeMapper::COMPOSITE_BLEND && !maximum)
  {
    vtkWarningMacro("Only composite and maximum intensity blending are implemented; rendering "
                    "with composite.");
  }

  int width, height, x0, y0;
  renderer->GetTiledSizeAndOrigin(&width, &height, &x0, &y0);
  if (width <= 0 || height <= 0)
  {
    return;
  }
  // World -> clip, through the volume's own matrix.
  vtkCamera* camera = renderer->GetActiveCamera();
  vtkNew<vtkMatrix4x4> worldToClip;
  vtkMatrix4x4::Multiply4x4(
    camera->GetCompositeProjectionTransformMatrix(renderer->GetTiledAspectRatio(), -1, 1),
    volume->GetMatrix(), worldToClip);
  obuffer::SplatCamera view;
  for (int r = 0; r < 4; ++r)
  {
    for (int c = 0; c < 4; ++c)
    {
      view.WorldToClip[4 * r + c] = worldToClip->GetElement(r, c);
    }
  }
  // The eye and the view direction in the volume's data coordinates.
  vtkNew<vtkMatrix4x4> dataFromWorld;
  vtkMatrix4x4::Invert(volume->GetMatrix(), dataFromWorld);
  double eye[4] = { 0, 0, 0, 1 }, focal[4] = { 0, 0, 0, 1 };
  camera->GetPosition(eye);
  camera->GetFocalPoint(focal);
  dataFromWorld->MultiplyPoint(eye, eye);
  dataFromWorld->MultiplyPoint(focal, focal);
  double direction[3] = { focal[0] - eye[0], focal[1] - eye[1], focal[2] - eye[2] };
  const double length = std::sqrt(direction[0] * direction[0] + direction[1] * direction[1] +
    direction[2] * direction[2]);
  for (int a = 0; a < 3; ++a)
  {
    view.Eye[a] = eye[a];
    view.Direction[a] = length > 0 ? direction[a] / length : (a == 2 ? -1.0 : 0.0);
    view.Light[a] = -view.Direction[a]; // a headlight
  }
  view.Parallel = camera->GetParallelProjection() != 0;
  view.Width = width;
  view.Height = height;
  in.Depth.clear();
  // Only geometry drawn before the volumes can be in the depth buffer: with nothing but
  // volumes in the renderer, skip reading it back (a round trip through the GL driver).
  bool geometry = false;
  vtkPropCollection* props = renderer->GetViewProps();
  vtkCollectionSimpleIterator it;
  props->InitTraversal(it);
  while (vtkProp* prop = props->GetNextProp(it))
  {
    geometry = geometry || (prop->GetVisibility() && !vtkVolume::SafeDownCast(prop));
  }
  if (this->IntermixIntersectingGeometry && geometry)
  {
    in.Depth.resize(static_cast<size_t>(width) * height);
    if (renderer->GetRenderWindow()->GetZbufferData(
          x0, y0, x0 + width - 1, y0 + height - 1, in.Depth.data()) != VTK_ERROR &&
      std::any_of(in.Depth.begin(), in.Depth.end(), [](float z) { return z < 1.0f; }))
    {
      view.Depth = in.Depth.data(); // (all at the far plane: nothing to test against)
    }
    else
    {
      in.Depth.clear();
    }
  }

  Level& level = this->LevelFor(view);
  this->Classify(level, property, !this->SkipTransparentBricks);
  vtkOBuffer* ob = level.OBuffer;
  obuffer::SplatInput input;
  ob->GetGrid(input.BaseGrid);
  input.NumberOfBricks = ob->GetNumberOfBricks();
  input.BrickKeys = reinterpret_cast<const std::int64_t*>(ob->GetBrickKeysArray()->GetPointer(0));
  input.BrickStarts =
    reinterpret_cast<const std::int64_t*>(ob->GetBrickStartsArray()->GetPointer(0));
  input.LocalIndex = ob->GetLocalIndexArray()->GetPointer(0);
  vtkDataArray* offsets = ob->GetOffsetsArray();
  if (auto* a8 = vtkUnsignedCharArray::SafeDownCast(offsets))
  {
    input.Offsets8 = a8->GetPointer(0);
  }
  else if (auto* a16 = vtkUnsignedShortArray::SafeDownCast(offsets))
  {
    input.Offsets16 = a16->GetPointer(0);
  }
  else
  {
    input.OffsetsFloat = vtkFloatArray::SafeDownCast(offsets)->GetPointer(0);
  }
  if (vtkUnsignedCharArray* levels = ob->GetLevelsArray())
  {
    input.Levels = levels->GetPointer(0);
    input.MaximumLevel = static_cast<int>(levels->GetValueRange()[1]);
  }
  input.Samples = level.Samples.get();
  input.Normals = level.Normals;
  input.Materials = level.Materials;
  input.BrickMaximum = maximum ? level.BrickMaximum.data() : nullptr;
  input.NumberOfMaterials = level.MaterialsUsed;
  input.VisibleEnds = level.VisibleEnds.data();
  input.VisibleOffsets = level.VisibleOffsets.data();

  obuffer::SplatOptions options;
  options.LookupTableWarping = this->UseLookupTableWarping;
  options.CullOutsideFrustum = this->CullOutsideFrustum;
  options.EarlyTermination = this->EarlyTermination;
  options.SkipInvisibleBricks = this->SkipTransparentBricks;
  options.VolumeFootprint = this->VolumeFootprint;
  options.SurfaceFootprint = this->SurfaceFootprint;
  options.MaximumIntensity = maximum;

  in.Image.resize(static_cast<size_t>(4) * width * height);
  in.ImageSize[0] = width;
  in.ImageSize[1] = height;
  obuffer::SplatStatistics stats;
  const auto splatStart = std::chrono::steady_clock::now();
  if (!obuffer::RenderSplats(input, view, options, in.Image.data(), &stats))
  {
    vtkErrorMacro("The O-buffer's arrays are incomplete.");
    return;
  }
  this->LastSplatTime =
    std::chrono::duration<double>(std::chrono::steady_clock::now() - splatStart).count();
  this->LastNumberOfBricks = stats.Bricks;
  this->LastBricksTransparent = stats.BricksInvisible;
  this->LastBricksCulled = stats.BricksCulled;
  this->LastBricksOccluded = stats.BricksOccluded;
  this->LastRowsSkipped = stats.RowsSkipped;
  this->LastSamplesWarped = stats.SamplesWarped;
  this->LastSamplesSplatted = stats.SamplesSplatted;
  this->LastStripHandovers = stats.Handovers;

  // Premultiplied RGBA over whatever is drawn, in front of it (the depth test was done per
  // sample against the depth buffer), each pixel where it was rendered. Only the rectangle the
  // splats can have touched is drawn: the pixels outside it are transparent and would add
  // nothing.
  if (!in.Display.Draw(renderer, in.Image.data(), in.ImageSize, stats.Drawn))
  {
    vtkErrorMacro("Could not draw the splatted image: no OpenGL texture or shader.");
  }
}

void vtkOBufferVolumeMapper::ReleaseGraphicsResources(vtkWindow* window)
{
  this->Internal->Display.ReleaseGraphicsResources(window);
}

void vtkOBufferVolumeMapper::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "GradientMagnitudeArrayName: "
     << (this->GradientMagnitudeArrayName ? this->GradientMagnitudeArrayName : "(none)") << "\n";
  os << indent << "UseLookupTableWarping: " << this->UseLookupTableWarping << "\n";
  os << indent << "SkipTransparentBricks: " << this->SkipTransparentBricks << "\n";
  os << indent << "CullOutsideFrustum: " << this->CullOutsideFrustum << "\n";
  os << indent << "EarlyTermination: " << this->EarlyTermination << "\n";
  os << indent << "IntermixIntersectingGeometry: " << this->IntermixIntersectingGeometry << "\n";
  os << indent << "SourceArrayName: " << (this->SourceArrayName ? this->SourceArrayName : "(none)")
     << "\n";
  os << indent << "VolumeFootprint: " << this->VolumeFootprint << "\n";
  os << indent << "SurfaceFootprint: " << this->SurfaceFootprint << "\n";
  os << indent << "LevelOfDetail: " << this->LevelOfDetail << "\n";
  os << indent << "LevelOfDetailCellPixels: " << this->LevelOfDetailCellPixels << "\n";
}
