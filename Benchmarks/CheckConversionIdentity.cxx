// SPDX-License-Identifier: BSD-3-Clause
/**
 * CheckConversionIdentity: a fingerprint of every array that point conversion produces, so
 * that an optimization of vtkOBufferBuilder::Finalize or vtkPolyDataToOBuffer can be shown to
 * leave the output bit-identical (run it on the old and the new build and compare) and
 * deterministic (run it with --threads 1 and --threads 2, or VTK_SMP_BACKEND_IN_USE=Sequential,
 * and compare). Not a benchmark: it times nothing.
 *
 * Cases: the aligned bunny scans and 1M points on the bunny mesh (BenchmarkCommon.h), each with
 * point attributes (a float triple, the active scalars; an int id; an unsigned char), through
 * vtkPolyDataToOBuffer in uniform and nonuniform mode at several resolutions and bits per axis
 * (float offsets included), through an explicit box that drops points, and through
 * vtkOBufferBuilder directly with KEEP_HIGHEST_PRIORITY and deleted samples. Prints one JSON
 * document: per case, the sample and brick counts and an FNV-1a hash of each array's bytes
 * (structure arrays, attributes, and the active attribute names).
 */
#include "BenchmarkCommon.h"

#include "OBufferGrid.h"
#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkIntArray.h"
#include "vtkOBuffer.h"
#include "vtkOBufferBuilder.h"
#include "vtkPointData.h"
#include "vtkPolyDataToOBuffer.h"
#include "vtkUnsignedCharArray.h"

#include <iostream>

#ifndef OBUFFER_DATA_DIR
#define OBUFFER_DATA_DIR "Testing/Data"
#endif

namespace
{
std::uint64_t Fnv1a(const void* data, size_t size, std::uint64_t h = 1469598103934665603ull)
{
  const unsigned char* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < size; ++i)
  {
    h = (h ^ p[i]) * 1099511628211ull;
  }
  return h;
}

std::string Hex(std::uint64_t h)
{
  char buf[20];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::string HashArray(vtkAbstractArray* a)
{
  auto* d = vtkDataArray::SafeDownCast(a);
  if (!d)
  {
    return "not a data array";
  }
  std::uint64_t h = Fnv1a(nullptr, 0);
  const int type = d->GetDataType();
  const int comps = d->GetNumberOfComponents();
  const vtkIdType values = d->GetNumberOfValues();
  h = Fnv1a(&type, sizeof(type), h);
  h = Fnv1a(&comps, sizeof(comps), h);
  h = Fnv1a(&values, sizeof(values), h);
  if (values > 0)
  {
    h = Fnv1a(d->GetVoidPointer(0), static_cast<size_t>(values) * d->GetDataTypeSize(), h);
  }
  return Hex(h);
}

void WriteFingerprint(obench::Json& json, const std::string& name, vtkOBuffer* ob)
{
  json.BeginObject();
  json.Value("case", name);
  json.Value("samples", static_cast<long long>(ob->GetNumberOfSamples()));
  json.Value("bricks", static_cast<long long>(ob->GetNumberOfBricks()));
  json.BeginObject("point_data");
  vtkPointData* pd = ob->GetPointData();
  for (int i = 0; i < pd->GetNumberOfArrays(); ++i)
  {
    vtkAbstractArray* a = pd->GetAbstractArray(i);
    json.Value(a->GetName() ? a->GetName() : "(unnamed)", HashArray(a));
  }
  json.EndObject();
  json.BeginObject("field_data");
  vtkFieldData* fd = ob->GetFieldData();
  for (int i = 0; i < fd->GetNumberOfArrays(); ++i)
  {
    vtkAbstractArray* a = fd->GetAbstractArray(i);
    json.Value(a->GetName() ? a->GetName() : "(unnamed)", HashArray(a));
  }
  json.EndObject();
  json.BeginObject("active_attributes");
  for (int t = 0; t < vtkDataSetAttributes::NUM_ATTRIBUTES; ++t)
  {
    vtkAbstractArray* a = pd->GetAbstractAttribute(t);
    if (a)
    {
      json.Value(
        vtkDataSetAttributes::GetAttributeTypeAsString(t), a->GetName() ? a->GetName() : "");
    }
  }
  json.EndObject();
  json.EndObject();
}

/// The input with three attribute arrays, the float triple as active scalars.
vtkSmartPointer<vtkPolyData> WithAttributes(vtkPolyData* input)
{
  const vtkIdType n = input->GetNumberOfPoints();
  auto out = vtkSmartPointer<vtkPolyData>::New();
  out->ShallowCopy(input);
  vtkNew<vtkFloatArray> triple;
  triple->SetName("Triple");
  triple->SetNumberOfComponents(3);
  triple->SetNumberOfTuples(n);
  vtkNew<vtkIntArray> id;
  id->SetName("Id");
  id->SetNumberOfTuples(n);
  vtkNew<vtkUnsignedCharArray> byte;
  byte->SetName("Byte");
  byte->SetNumberOfTuples(n);
  for (vtkIdType i = 0; i < n; ++i)
  {
    double x[3];
    input->GetPoint(i, x);
    triple->SetTuple3(i, x[2] * 3.0, x[0] - x[1], static_cast<double>(i % 977));
    id->SetValue(i, static_cast<int>(i));
    byte->SetValue(i, static_cast<unsigned char>((i * 2654435761u) >> 24));
  }
  out->GetPointData()->AddArray(triple);
  out->GetPointData()->AddArray(id);
  out->GetPointData()->AddArray(byte);
  out->GetPointData()->SetActiveScalars("Triple");
  return out;
}
} // namespace

int main(int argc, char* argv[])
{
  try
  {
    const std::string dataDir = obench::Option(argc, argv, "--data", OBUFFER_DATA_DIR);
    const int threads = std::stoi(obench::Option(argc, argv, "--threads", "0"));
    vtkSMPTools::Initialize(threads);
    const auto inputs = obench::LoadInputs(dataDir, { 1000000 }, 20030519, true);

    obench::Json json;
    json.BeginObject();
    json.Value("check", "conversion_identity");
    obench::WriteEnvironment(json);
    json.BeginArray("cases");
    for (const obench::PointSet& set : inputs)
    {
      std::cerr << "[conversion_identity] " << set.Name << std::endl;
      vtkSmartPointer<vtkPolyData> input = WithAttributes(set.Data);
      struct Config
      {
        int Resolution;
        int Bits;
        bool Uniform;
      };
      const Config configs[] = { { 512, 8, false }, { 512, 8, true }, { 1024, 8, false },
        { 1024, 8, true }, { 200, 4, true }, { 300, 16, false }, { 64, 0, true },
        { 700, 0, false }, { 37, 12, true },
        // Beyond 2^32 keys (the 64-bit sort path): 10^5 cells along the longest axis.
        { 100000, 8, false }, { 100000, 10, true } };
      for (const Config& c : configs)
      {
        vtkNew<vtkPolyDataToOBuffer> filter;
        filter->SetInputData(input);
        filter->SetResolution(c.Resolution);
        filter->SetBitsPerAxis(c.Bits);
        filter->SetMode(
          c.Uniform ? vtkPolyDataToOBuffer::UNIFORM : vtkPolyDataToOBuffer::NONUNIFORM);
        filter->Update();
        WriteFingerprint(json,
          set.Name + (c.Uniform ? "/uniform" : "/nonuniform") + "/res" +
            std::to_string(c.Resolution) + "/bits" + std::to_string(c.Bits),
          vtkOBuffer::SafeDownCast(filter->GetOutput()));
      }
      // An explicit box over the lower half of the bounds: points outside are dropped.
      {
        double b[6];
        input->GetBounds(b);
        b[1] = 0.5 * (b[0] + b[1]);
        b[3] = 0.5 * (b[2] + b[3]);
        vtkNew<vtkPolyDataToOBuffer> filter;
        filter->SetInputData(input);
        filter->SetBounds(b);
        filter->SetResolution(256);
        filter->SetModeToNonuniform();
        filter->Update();
        WriteFingerprint(json, set.Name + "/nonuniform/box/res256/bits8",
          vtkOBuffer::SafeDownCast(filter->GetOutput()));
      }
      // The builder directly: priority rule, deleted samples, points outside the grid.
      for (int rule : { vtkOBufferBuilder::KEEP_HIGHEST_PRIORITY, vtkOBufferBuilder::KEEP_NEAREST,
             vtkOBufferBuilder::KEEP_ALL })
      {
        double b[6];
        input->GetBounds(b);
        b[5] = 0.5 * (b[4] + b[5]);
        obuffer::Grid grid;
        obuffer::FitGrid(b, 128, nullptr, 3, 6, grid);
        vtkNew<vtkOBufferBuilder> builder;
        builder->SetGrid(grid);
        builder->SetCellRule(rule);
        builder->SetPriorityArrayName("Byte");
        const vtkIdType n = input->GetNumberOfPoints();
        builder->SetNumberOfSamples(n);
        vtkSMPTools::For(0, n, [&](vtkIdType begin, vtkIdType end) {
          double x[3];
          for (vtkIdType i = begin; i < end; ++i)
          {
            input->GetPoint(i, x);
            builder->SetSample(i, x);
          }
        });
        for (vtkIdType i = 0; i < n; i += 7)
        {
          builder->DeleteSample(i);
        }
        builder->GetSampleData()->ShallowCopy(input->GetPointData());
        vtkNew<vtkOBuffer> ob;
        builder->Finalize(ob);
        WriteFingerprint(
          json, set.Name + "/builder/rule" + std::to_string(rule) + "/res128/bits6", ob);
      }
    }
    json.EndArray();
    json.EndObject();
    std::cout << json.Str();
  }
  catch (const std::exception& e)
  {
    std::cerr << "CheckConversionIdentity: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}
