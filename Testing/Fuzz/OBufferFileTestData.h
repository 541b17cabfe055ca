// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file   OBufferFileTestData.h
 * @brief  Small, deterministic O-buffers for the .obuf file tests and the fuzzer's seed corpus,
 *         and in-memory write/read helpers. Header-only: TestOBufferFiles and MakeOBufferSeeds
 *         both include it.
 */
#ifndef OBufferFileTestData_h
#define OBufferFileTestData_h

#include "OBufferGrid.h"
#include "vtkCommand.h"
#include "vtkDataSetAttributes.h"
#include "vtkDoubleArray.h"
#include "vtkExecutive.h"
#include "vtkFloatArray.h"
#include "vtkIdTypeArray.h"
#include "vtkNew.h"
#include "vtkOBuffer.h"
#include "vtkOBufferBuilder.h"
#include "vtkOBufferReader.h"
#include "vtkOBufferWriter.h"
#include "vtkPointData.h"
#include "vtkSmartPointer.h"
#include "vtkTypeInt64Array.h"
#include "vtkUnsignedCharArray.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace obuffer_test
{
/// What MakeOBuffer builds.
struct Spec
{
  int Dimension = 3;       ///< 2 or 3
  int Bits = 8;            ///< 0 (float offsets) or 1..16
  bool Nonuniform = false; ///< several samples per cell (KEEP_ALL) or one (KEEP_NEAREST)
  bool Attributes = true;  ///< float scalars, uchar RGB, double normals, int64 and id arrays
  int Samples = 200;       ///< samples inserted (uniform mode keeps one per cell)
  unsigned Seed = 1;
};

/// Records the error events of the objects it observes, so that tests see the messages and the
/// console stays quiet.
class ErrorCatcher : public vtkCommand
{
public:
  static ErrorCatcher* New() { return new ErrorCatcher; }
  void Execute(vtkObject*, unsigned long, void* data) override
  {
    this->Messages.emplace_back(data ? static_cast<const char*>(data) : "");
  }
  std::vector<std::string> Messages;
};

/**
 * An O-buffer on a base grid whose bricks are partly outside the grid (37 x 21 x 18 points in
 * 3D: 3 x 2 x 2 bricks of 16^3; 130 x 70 in 2D: 3 x 2 bricks of 64^2), with samples at random
 * grid points and random offsets, the extreme offsets -1/2 and +1/2 among them.
 */
inline vtkSmartPointer<vtkOBuffer> MakeOBuffer(const Spec& spec)
{
  obuffer::Grid grid;
  grid.Dimension = spec.Dimension;
  grid.BitsPerAxis = spec.Bits;
  if (spec.Dimension == 3)
  {
    const double origin[3] = { -3.0, 1.5, 0.25 };
    const double spacing[3] = { 0.5, 0.25, 1.0 / 3.0 };
    const std::int64_t dims[3] = { 37, 21, 18 };
    for (int a = 0; a < 3; ++a)
    {
      grid.Origin[a] = origin[a];
      grid.Spacing[a] = spacing[a];
      grid.Dimensions[a] = dims[a];
    }
  }
  else
  {
    const double origin[3] = { 10.0, -2.0, 0.5 };
    const double spacing[3] = { 0.1, 0.2, 1.0 };
    const std::int64_t dims[3] = { 130, 70, 1 };
    for (int a = 0; a < 3; ++a)
    {
      grid.Origin[a] = origin[a];
      grid.Spacing[a] = spacing[a];
      grid.Dimensions[a] = dims[a];
    }
  }
  vtkNew<vtkOBufferBuilder> builder;
  if (!builder->SetGrid(grid))
  {
    return nullptr;
  }
  builder->SetCellRule(
    spec.Nonuniform ? vtkOBufferBuilder::KEEP_ALL : vtkOBufferBuilder::KEEP_NEAREST);
  std::mt19937 rng(spec.Seed);
  std::uniform_real_distribution<double> offset(-0.5, 0.5);
  // Nonuniform: draw the grid points from a few so that cells get several samples.
  std::vector<std::int64_t> points;
  for (int i = 0; i < (spec.Nonuniform ? spec.Samples / 4 + 1 : spec.Samples); ++i)
  {
    std::int64_t p = 0;
    for (int a = spec.Dimension - 1; a >= 0; --a)
    {
      p = p * grid.Dimensions[a] +
        std::uniform_int_distribution<std::int64_t>(0, grid.Dimensions[a] - 1)(rng);
    }
    points.push_back(p);
  }
  builder->SetNumberOfSamples(spec.Samples);
  for (int i = 0; i < spec.Samples; ++i)
  {
    std::int64_t p = points[std::uniform_int_distribution<size_t>(0, points.size() - 1)(rng)];
    std::int64_t ijk[3] = { 0, 0, 0 };
    double o[3] = { 0.0, 0.0, 0.0 };
    for (int a = 0; a < spec.Dimension; ++a)
    {
      ijk[a] = p % grid.Dimensions[a];
      p /= grid.Dimensions[a];
      o[a] = i % 7 == 1 ? -0.5 : (i % 7 == 2 ? 0.5 : offset(rng));
    }
    if (i == 0)
    {
      for (int a = 0; a < spec.Dimension; ++a)
      {
        ijk[a] = grid.Dimensions[a] - 1; // the far corner, in the partial brick
      }
    }
    builder->SetSample(i, ijk, o);
  }
  if (spec.Attributes)
  {
    vtkPointData* pd = builder->GetSampleData();
    vtkNew<vtkFloatArray> density;
    density->SetName("Density");
    vtkNew<vtkUnsignedCharArray> colors;
    colors->SetName("Colors");
    colors->SetNumberOfComponents(3);
    vtkNew<vtkDoubleArray> normals;
    normals->SetName("Normals");
    normals->SetNumberOfComponents(3);
    vtkNew<vtkTypeInt64Array> source;
    source->SetName("SourceId");
    vtkNew<vtkIdTypeArray> ids;
    ids->SetName("GlobalIds");
    density->SetNumberOfTuples(spec.Samples);
    colors->SetNumberOfTuples(spec.Samples);
    normals->SetNumberOfTuples(spec.Samples);
    source->SetNumberOfTuples(spec.Samples);
    ids->SetNumberOfTuples(spec.Samples);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    // Values whose bits a lossy round trip would change: -0, NaN, infinities, denormals.
    const float special[] = { -0.0f, std::numeric_limits<float>::quiet_NaN(),
      std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity(),
      std::numeric_limits<float>::denorm_min(), std::numeric_limits<float>::max() };
    for (int i = 0; i < spec.Samples; ++i)
    {
      density->SetValue(i, i < 6 ? special[i] : static_cast<float>(unit(rng) * 1000.0));
      for (int c = 0; c < 3; ++c)
      {
        colors->SetValue(3 * i + c, static_cast<unsigned char>(rng() & 0xff));
        normals->SetValue(3 * i + c, i == 3 ? -0.0 : unit(rng));
      }
      source->SetValue(i, static_cast<vtkTypeInt64>(rng()) * (i % 2 ? -4099 : 77777777));
      ids->SetValue(i, i);
    }
    pd->AddArray(density);
    pd->AddArray(colors);
    pd->AddArray(normals);
    pd->AddArray(source);
    pd->AddArray(ids);
    pd->SetActiveAttribute("Density", vtkDataSetAttributes::SCALARS);
    pd->SetActiveAttribute("Normals", vtkDataSetAttributes::NORMALS);
    pd->SetActiveAttribute("GlobalIds", vtkDataSetAttributes::GLOBALIDS);
  }
  auto out = vtkSmartPointer<vtkOBuffer>::New();
  if (!builder->Finalize(out))
  {
    return nullptr;
  }
  return out;
}

/// An O-buffer without samples on the grid of MakeOBuffer.
inline vtkSmartPointer<vtkOBuffer> MakeEmptyOBuffer(int dimension, int bits)
{
  Spec spec;
  spec.Dimension = dimension;
  spec.Bits = bits;
  spec.Samples = 0;
  spec.Attributes = false;
  return MakeOBuffer(spec);
}

/// The .obuf image of an O-buffer, or "" (and `error` set) when the writer fails.
inline std::string WriteToString(vtkPolyData* data, int level, std::string* error = nullptr)
{
  vtkNew<vtkOBufferWriter> writer;
  vtkNew<ErrorCatcher> errors;
  writer->AddObserver(vtkCommand::ErrorEvent, errors);
  writer->SetInputData(data);
  writer->WriteToOutputStringOn();
  writer->SetCompressionLevel(level);
  const int ok = writer->Write();
  if (!ok || !errors->Messages.empty())
  {
    if (error)
    {
      *error = errors->Messages.empty() ? "the writer failed" : errors->Messages.front();
    }
    return std::string();
  }
  return writer->GetOutputString();
}

/// What reading an .obuf image gave.
struct ReadResult
{
  vtkSmartPointer<vtkOBuffer> Output; ///< the reader's output (empty after a failure)
  std::string LastError;              ///< vtkOBufferReader::GetLastError()
  std::vector<std::string> Messages;  ///< the error events of the reader and its executive
};

inline ReadResult ReadFromString(const std::string& bytes)
{
  vtkNew<vtkOBufferReader> reader;
  vtkNew<ErrorCatcher> errors;
  reader->AddObserver(vtkCommand::ErrorEvent, errors);
  reader->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, errors);
  reader->ReadFromInputStringOn();
  reader->SetInputString(bytes);
  reader->Update();
  ReadResult result;
  result.Output = reader->GetOBufferOutput();
  result.LastError = reader->GetLastError();
  result.Messages = errors->Messages;
  return result;
}

} // namespace obuffer_test

#endif
