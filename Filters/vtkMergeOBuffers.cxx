// SPDX-License-Identifier: BSD-3-Clause
#include "vtkMergeOBuffers.h"

#include "OBufferBulkAllocator.h"
#include "OBufferGrid.h"
#include "vtkAlgorithm.h"
#include "vtkCommand.h"
#include "vtkDataArray.h"
#include "vtkExecutive.h"
#include "vtkFieldData.h"
#include "vtkIdTypeArray.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkOBuffer.h"
#include "vtkOBufferBuilder.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkPolyDataToOBuffer.h"
#include "vtkSMPTools.h"
#include "vtkSmartPointer.h"
#include "vtkStringArray.h"
#include "vtkTypeInt64Array.h"
#include "vtkUnsignedCharArray.h"
#include "vtkUnsignedShortArray.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>
#include <utility>

vtkStandardNewMacro(vtkMergeOBuffers);

namespace obuffer
{
/// What the merge knows about one input.
struct MergeInput
{
  vtkPolyData* Original = nullptr;     // as connected: its field data names the sources
  vtkSmartPointer<vtkOBuffer> OBuffer; // adopted, or converted on the way
  bool Plain = false;                  // converted on the way
  bool Empty = true;                   // no sample (no point, for a plain input)
  double Bounds[6] = { 0, 0, 0, 0, 0, 0 };
  vtkIdType FirstSample = 0; // id of its first sample in the builder
  vtkIdType NumberOfSamples = 0;
  int FirstSource = 0;
  int NumberOfSources = 1;
  vtkDataArray* SourceIds = nullptr; // a valid SourceId of a merge, or null
  double Priority = 0.0;
};
} // namespace obuffer

namespace
{
using obuffer::MergeInput;

/// Largest number of sources one input may bring (a merge of merges).
constexpr double MaximumSourcesPerInput = 1 << 24;

/// Collects the error and warning messages of an internal filter, so that the merge repeats
/// them under its own name.
class MessageCollector : public vtkCommand
{
public:
  static MessageCollector* New() { return new MessageCollector; }
  void Execute(vtkObject*, unsigned long event, void* data) override
  {
    const std::string text = data ? static_cast<const char*>(data) : "";
    std::string& first = event == vtkCommand::ErrorEvent ? this->Error : this->Warning;
    first = first.empty() ? text : first;
  }
  std::string Error;   // the first one: the executive's follow-up says less
  std::string Warning; // the first one
};

/// The message text of a vtkErrorMacro, without the "ERROR: In file, line n\nclass (ptr): ".
std::string MessageBody(const std::string& text)
{
  const size_t colon = text.find("): ");
  std::string body = colon == std::string::npos ? text : text.substr(colon + 3);
  while (!body.empty() && (body.back() == '\n' || body.back() == ' '))
  {
    body.pop_back();
  }
  return body;
}

/// Index of the first point with a non-finite coordinate, or -1.
vtkIdType FirstNonFinitePoint(vtkPoints* points)
{
  const vtkIdType n = points->GetNumberOfPoints();
  std::atomic<vtkIdType> first(n);
  vtkSMPTools::For(0, n, [&](vtkIdType begin, vtkIdType end) {
    double x[3];
    for (vtkIdType i = begin; i < end && i < first.load(std::memory_order_relaxed); ++i)
    {
      points->GetPoint(i, x);
      if (!std::isfinite(x[0]) || !std::isfinite(x[1]) || !std::isfinite(x[2]))
      {
        vtkIdType seen = first.load();
        while (i < seen && !first.compare_exchange_weak(seen, i))
        {
        }
        return;
      }
    }
  });
  return first.load() == n ? -1 : first.load();
}

bool IsFloating(int type)
{
  return type == VTK_FLOAT || type == VTK_DOUBLE;
}

/**
 * A type that holds the values of all these types exactly (see the class comment): float when
 * a floating type meets only small integers, double for larger ones; for integers only the
 * smallest integral type covering every range.
 */
int CommonType(const std::vector<vtkDataArray*>& arrays)
{
  const int first = arrays.front()->GetDataType();
  bool same = true, floating = false, needsDouble = false;
  double lo = 0.0, hi = 0.0;
  for (vtkDataArray* a : arrays)
  {
    const int t = a->GetDataType();
    same = same && t == first;
    floating = floating || IsFloating(t);
    needsDouble = needsDouble || t == VTK_DOUBLE || (!IsFloating(t) && a->GetDataTypeSize() >= 4);
    lo = std::min(lo, vtkDataArray::GetDataTypeMin(t));
    hi = std::max(hi, vtkDataArray::GetDataTypeMax(t));
  }
  if (same)
  {
    return first;
  }
  if (floating)
  {
    return needsDouble ? VTK_DOUBLE : VTK_FLOAT;
  }
  for (int t : { VTK_UNSIGNED_CHAR, VTK_SIGNED_CHAR, VTK_UNSIGNED_SHORT, VTK_SHORT,
         VTK_UNSIGNED_INT, VTK_INT, VTK_UNSIGNED_LONG_LONG, VTK_LONG_LONG })
  {
    if (vtkDataArray::GetDataTypeMin(t) <= lo && vtkDataArray::GetDataTypeMax(t) >= hi)
    {
      return t;
    }
  }
  return VTK_DOUBLE;
}

/**
 * Call f(id, ijk, offset) for every sample of an O-buffer: its grid point and its decoded
 * offset (grid units; 0 beyond the grid's dimension). In parallel over bricks; each id once.
 * A sample of an adaptive O-buffer with level L decodes with bits + L bits (OBufferGrid.h).
 */
template <typename F>
void ForEachSample(vtkOBuffer* ob, const F& f)
{
  obuffer::Grid g;
  ob->GetGrid(g);
  vtkTypeInt64Array* keys = ob->GetBrickKeysArray();
  vtkIdTypeArray* startsArray = ob->GetBrickStartsArray();
  vtkUnsignedShortArray* localArray = ob->GetLocalIndexArray();
  vtkDataArray* offsets = ob->GetOffsetsArray();
  if (!keys || !startsArray || !localArray || !offsets || ob->GetNumberOfSamples() == 0)
  {
    return;
  }
  const vtkTypeInt64* brickKeys = keys->GetPointer(0);
  const vtkIdType* starts = startsArray->GetPointer(0);
  const unsigned short* local = localArray->GetPointer(0);
  const int d = g.Dimension;
  const int type = offsets->GetDataType();
  const void* raw = offsets->GetVoidPointer(0);
  auto* levelsArray =
    vtkUnsignedCharArray::SafeDownCast(ob->GetPointData()->GetAbstractArray(vtkOBuffer::LevelsArrayName()));
  const unsigned char* levels =
    levelsArray && levelsArray->GetNumberOfTuples() == ob->GetNumberOfSamples()
    ? levelsArray->GetPointer(0)
    : nullptr;
  vtkSMPTools::For(0, keys->GetNumberOfTuples(), [&](vtkIdType b0, vtkIdType b1) {
    for (vtkIdType b = b0; b < b1; ++b)
    {
      for (vtkIdType s = starts[b]; s < starts[b + 1]; ++s)
      {
        std::int64_t ijk[3];
        g.GridPoint(brickKeys[b], local[s], ijk);
        double o[3] = { 0.0, 0.0, 0.0 };
        const int bits = g.BitsPerAxis == 0 ? 0
                                            : std::min(obuffer::MaximumBitsPerAxis,
                                                g.BitsPerAxis + (levels ? levels[s] : 0));
        for (int a = 0; a < d; ++a)
        {
          const size_t v = static_cast<size_t>(s) * d + a;
          if (type == VTK_FLOAT)
          {
            o[a] = static_cast<const float*>(raw)[v];
          }
          else if (type == VTK_UNSIGNED_CHAR)
          {
            o[a] = obuffer::DequantizeOffset(static_cast<const unsigned char*>(raw)[v], bits);
          }
          else
          {
            o[a] = obuffer::DequantizeOffset(static_cast<const unsigned short*>(raw)[v], bits);
          }
        }
        f(s, ijk, o);
      }
    }
  });
}

/**
 * When `in` is a 3D grid aligned with `out` (bitwise equal spacing, origins a whole number of
 * cells apart to within 1e-6 cells), the shift of its grid points.
 */
bool AlignedShift(const obuffer::Grid& in, const obuffer::Grid& out, std::int64_t shift[3])
{
  if (in.Dimension != 3 || out.Dimension != 3)
  {
    return false;
  }
  for (int a = 0; a < 3; ++a)
  {
    if (in.Spacing[a] != out.Spacing[a])
    {
      return false;
    }
    const double s = (in.Origin[a] - out.Origin[a]) / out.Spacing[a];
    const double r = std::nearbyint(s);
    if (!(std::fabs(s - r) <= 1e-6) || !(std::fabs(r) <= 4.0 * obuffer::MaximumDimension))
    {
      return false;
    }
    shift[a] = static_cast<std::int64_t>(r);
  }
  return true;
}

/**
 * Squared distance of a placed sample to its grid point, as the output stores it: for
 * quantized offsets the integer sum of (2q + 1 - L)^2 (exactly the order of the decoded
 * distances), for float offsets the sum of the squared stored floats.
 */
double StoredDistance2(const double offset[3], int bits)
{
  double r2 = 0.0;
  for (int a = 0; a < 3; ++a)
  {
    if (bits > 0)
    {
      const double k = 2.0 * obuffer::QuantizeOffset(offset[a], bits) + 1.0 -
        static_cast<double>(std::uint32_t(1) << bits);
      r2 += k * k;
    }
    else
    {
      const double f = obuffer::ClampFloatOffset(offset[a]);
      r2 += f * f;
    }
  }
  return r2;
}

/// Input owning builder id `id`.
size_t InputOf(const std::vector<MergeInput>& records, vtkIdType id)
{
  size_t lo = 0, hi = records.size();
  while (hi - lo > 1)
  {
    const size_t mid = (lo + hi) / 2;
    (records[mid].FirstSample <= id ? lo : hi) = mid;
  }
  return lo;
}

/// The first value of a string field array, or "".
std::string FieldString(vtkPolyData* data, const char* name, vtkIdType index = 0)
{
  auto* strings = vtkStringArray::SafeDownCast(data->GetFieldData()->GetAbstractArray(name));
  return strings && index < strings->GetNumberOfValues() ? strings->GetValue(index)
                                                         : std::string();
}
} // namespace

vtkMergeOBuffers::vtkMergeOBuffers() = default;
vtkMergeOBuffers::~vtkMergeOBuffers() = default;

int vtkMergeOBuffers::FillInputPortInformation(int port, vtkInformation* info)
{
  if (!this->Superclass::FillInputPortInformation(port, info))
  {
    return 0;
  }
  info->Set(vtkAlgorithm::INPUT_IS_REPEATABLE(), 1);
  // Optional, so that no input at all gets this filter's own error message.
  info->Set(vtkAlgorithm::INPUT_IS_OPTIONAL(), 1);
  return 1;
}

void vtkMergeOBuffers::SetInputPriority(int index, double priority)
{
  if (std::isnan(priority))
  {
    vtkErrorMacro("The priority of input " << index << " is NaN.");
    return;
  }
  auto found = this->InputPriorities.find(index);
  if (found == this->InputPriorities.end() || found->second != priority)
  {
    this->InputPriorities[index] = priority;
    this->Modified();
  }
}

double vtkMergeOBuffers::GetInputPriority(int index)
{
  auto found = this->InputPriorities.find(index);
  return found == this->InputPriorities.end() ? static_cast<double>(index) : found->second;
}

void vtkMergeOBuffers::RemoveAllInputPriorities()
{
  if (!this->InputPriorities.empty())
  {
    this->InputPriorities.clear();
    this->Modified();
  }
}

void vtkMergeOBuffers::SetInputName(int index, const char* name)
{
  const std::string value = name ? name : "";
  auto found = this->InputNames.find(index);
  if (found == this->InputNames.end() || found->second != value)
  {
    this->InputNames[index] = value;
    this->Modified();
  }
}

const char* vtkMergeOBuffers::GetInputName(int index)
{
  auto found = this->InputNames.find(index);
  return found == this->InputNames.end() ? "" : found->second.c_str();
}

void vtkMergeOBuffers::RemoveAllInputNames()
{
  if (!this->InputNames.empty())
  {
    this->InputNames.clear();
    this->Modified();
  }
}

const char* vtkMergeOBuffers::GetCellRuleAsString()
{
  switch (this->CellRule)
  {
    case KEEP_NEAREST:
      return "KeepNearest";
    case KEEP_BY_PRIORITY:
      return "KeepByPriority";
    default:
      return "KeepAll";
  }
}

int vtkMergeOBuffers::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkOBuffer* output = vtkOBuffer::GetData(outputVector);
  this->NumberOfDroppedSamples = 0;
  this->NumberOfRemovedSamples = 0;
  this->NumberOfSources = 0;
  if (!output)
  {
    vtkErrorMacro("The output is not an O-buffer.");
    return 0;
  }
  output->Initialize();
  std::vector<MergeInput> records;
  obuffer::Grid grid;
  if (!this->GatherInputs(inputVector[0], records) || !this->ChooseGrid(records, grid) ||
    !this->ConvertPlainInputs(records, grid))
  {
    return 0;
  }
  this->UpdateProgress(0.3);
  std::vector<std::string> names;
  this->AssignSources(records, names);

  vtkNew<vtkOBufferBuilder> builder;
  if (!builder->SetGrid(grid))
  {
    vtkErrorMacro("The output grid cannot be used.");
    return 0;
  }
  std::vector<std::uint64_t> keys;
  std::vector<double> distances;
  const vtkIdType placed = this->PlaceSamples(records, grid, builder, keys, distances);
  const bool anyInput = std::any_of(
    records.begin(), records.end(), [](const MergeInput& r) { return !r.Empty; });
  if (anyInput && placed == 0)
  {
    vtkErrorMacro("None of the inputs' samples lies inside the output grid: check Bounds and "
                  "Spacing.");
    return 0;
  }
  if (this->NumberOfDroppedSamples > 0)
  {
    vtkWarningMacro(<< this->NumberOfDroppedSamples
                    << " samples (or points of plain inputs) lie outside the output grid and "
                       "were dropped.");
  }
  this->UpdateProgress(0.5);
  if (this->CellRule != KEEP_ALL)
  {
    this->ApplyCellRule(records, keys, distances, builder);
  }
  std::vector<std::string> arrayNames;
  std::vector<unsigned char> has;
  if (!this->MergeAttributes(records, builder, arrayNames, has))
  {
    return 0;
  }
  this->UpdateProgress(0.7);
  builder->SetCellRule(vtkOBufferBuilder::KEEP_ALL); // the rule is applied above, per input
  if (!builder->Finalize(output))
  {
    vtkErrorMacro("Could not build the merged O-buffer.");
    output->Initialize();
    return 0;
  }
  this->AddSourceFieldData(output, names, arrayNames, has);
  this->UpdateProgress(1.0);
  return 1;
}

bool vtkMergeOBuffers::GatherInputs(
  vtkInformationVector* inputs, std::vector<MergeInput>& records)
{
  const int n = inputs ? inputs->GetNumberOfInformationObjects() : 0;
  if (n == 0)
  {
    vtkErrorMacro("No input: connect at least one O-buffer, mesh or point cloud.");
    return false;
  }
  records.resize(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i)
  {
    MergeInput& r = records[static_cast<size_t>(i)];
    r.Original = vtkPolyData::GetData(inputs, i);
    r.Priority = this->GetInputPriority(i);
    if (!r.Original)
    {
      vtkErrorMacro("Input " << i << " is not a vtkPolyData.");
      return false;
    }
    const bool carriesArrays =
      r.Original->GetPointData()->GetAbstractArray(vtkOBuffer::OffsetsArrayName()) ||
      r.Original->GetFieldData()->GetAbstractArray(vtkOBuffer::OriginArrayName());
    if (carriesArrays)
    {
      r.OBuffer = vtkSmartPointer<vtkOBuffer>::New();
      std::string why;
      if (!r.OBuffer->Adopt(r.Original, &why))
      {
        vtkErrorMacro("Input " << i << " carries O-buffer arrays, but not a consistent O-buffer: "
                               << why << ".");
        return false;
      }
      r.Empty = r.OBuffer->GetNumberOfSamples() == 0;
      if (!r.Empty)
      {
        r.OBuffer->GetPoints()->GetBounds(r.Bounds);
      }
      continue;
    }
    r.Plain = true;
    vtkPoints* points = r.Original->GetPoints();
    r.Empty = !points || points->GetNumberOfPoints() == 0;
    if (r.Empty)
    {
      continue;
    }
    const vtkIdType bad = FirstNonFinitePoint(points);
    if (bad >= 0)
    {
      vtkErrorMacro("Input " << i << ": point " << bad << " has a NaN or infinite coordinate.");
      return false;
    }
    points->GetBounds(r.Bounds);
  }
  return true;
}

bool vtkMergeOBuffers::ChooseGrid(const std::vector<MergeInput>& records, obuffer::Grid& grid)
{
  // The box: Bounds, or the union of the inputs' bounds.
  bool spacingSet = false, boundsSet = false;
  if (const char* why =
        obuffer::CheckGridRequest(this->Spacing, this->Bounds, spacingSet, boundsSet);
      *why)
  {
    vtkErrorMacro(<< why << ".");
    return false;
  }
  double box[6] = { 1.0, -1.0, 1.0, -1.0, 1.0, -1.0 };
  if (boundsSet)
  {
    std::copy(this->Bounds, this->Bounds + 6, box);
  }
  else
  {
    for (const MergeInput& r : records)
    {
      for (int a = 0; a < 3 && !r.Empty; ++a)
      {
        const bool first = box[2 * a] > box[2 * a + 1];
        box[2 * a] = first ? r.Bounds[2 * a] : std::min(box[2 * a], r.Bounds[2 * a]);
        box[2 * a + 1] =
          first ? r.Bounds[2 * a + 1] : std::max(box[2 * a + 1], r.Bounds[2 * a + 1]);
      }
    }
    if (box[0] > box[1])
    {
      vtkErrorMacro("Every input is empty: there is no box to fit a grid to (set Bounds and "
                    "Spacing for an empty O-buffer).");
      return false;
    }
  }
  // Bits: set, or the largest of the O-buffer inputs' (float offsets count as the largest).
  int bits = this->BitsPerAxis;
  if (bits < 0)
  {
    bits = -1;
    for (const MergeInput& r : records)
    {
      if (!r.Plain)
      {
        const int b = r.OBuffer->GetBitsPerAxis();
        bits = (b == 0 || bits == 0) ? 0 : std::max(bits, b);
      }
    }
    bits = bits < 0 ? 8 : bits;
  }
  // The reference grid: GridInput, or the 3D O-buffer input with the smallest cells.
  int reference = -1;
  if (!spacingSet)
  {
    if (this->GridInput >= 0)
    {
      const size_t g = static_cast<size_t>(this->GridInput);
      if (g >= records.size() || records[g].Plain || records[g].OBuffer->GetDimension() != 3)
      {
        vtkErrorMacro("GridInput " << this->GridInput << " is not a 3D O-buffer input (there are "
                                   << records.size() << " inputs).");
        return false;
      }
      reference = this->GridInput;
    }
    else
    {
      double smallest = std::numeric_limits<double>::infinity();
      for (size_t i = 0; i < records.size(); ++i)
      {
        const MergeInput& r = records[i];
        if (!r.Plain && r.OBuffer->GetDimension() == 3)
        {
          const double* h = r.OBuffer->GetSpacing();
          if (h[0] * h[1] * h[2] < smallest)
          {
            smallest = h[0] * h[1] * h[2];
            reference = static_cast<int>(i);
          }
        }
      }
    }
  }
  const char* why = "";
  if (reference >= 0)
  {
    // The reference's spacing, its origin moved by whole cells to cover the box.
    obuffer::Grid ref;
    records[static_cast<size_t>(reference)].OBuffer->GetGrid(ref);
    grid.Dimension = 3;
    grid.BitsPerAxis = bits;
    for (int a = 0; a < 3; ++a)
    {
      const double h = ref.Spacing[a];
      const double lo = std::floor(ref.GridCoordinate(a, box[2 * a]) + 0.5);
      const double hi = std::floor(ref.GridCoordinate(a, box[2 * a + 1]) + 0.5);
      const double points = hi - lo + 1.0;
      if (!std::isfinite(lo) || !std::isfinite(hi) ||
        !(points <= static_cast<double>(obuffer::MaximumDimension)))
      {
        vtkErrorMacro("The inputs' box needs more than 2^30 cells of input "
          << reference << "'s spacing along axis " << a << ": set Spacing explicitly.");
        return false;
      }
      grid.Spacing[a] = h;
      grid.Origin[a] = ref.Origin[a] + lo * h;
      grid.Dimensions[a] = static_cast<std::int64_t>(points);
    }
    why = grid.Validate();
  }
  else
  {
    why = obuffer::FitGrid(
      box, this->Resolution, spacingSet ? this->Spacing : nullptr, 3, bits, grid);
  }
  if (*why)
  {
    vtkErrorMacro("Cannot make the output grid: " << why << ".");
    return false;
  }
  return true;
}

bool vtkMergeOBuffers::ConvertPlainInputs(
  std::vector<MergeInput>& records, const obuffer::Grid& grid)
{
  // The grid's box: the converter fits the same cells to it.
  double box[6];
  for (int a = 0; a < 3; ++a)
  {
    box[2 * a] = grid.Origin[a] - 0.5 * grid.Spacing[a];
    box[2 * a + 1] =
      grid.Origin[a] + (static_cast<double>(grid.Dimensions[a]) - 0.5) * grid.Spacing[a];
  }
  for (size_t i = 0; i < records.size(); ++i)
  {
    MergeInput& r = records[i];
    if (!r.Plain)
    {
      continue;
    }
    r.OBuffer = vtkSmartPointer<vtkOBuffer>::New();
    if (r.Empty)
    {
      continue;
    }
    vtkNew<vtkPolyData> input;
    input->ShallowCopy(r.Original);
    vtkNew<vtkPolyDataToOBuffer> convert;
    convert->SetInputData(input);
    convert->SetSpacing(grid.Spacing[0], grid.Spacing[1], grid.Spacing[2]);
    convert->SetBounds(box);
    convert->SetBitsPerAxis(grid.BitsPerAxis);
    convert->SetMode(this->ConversionMode);
    vtkNew<MessageCollector> messages;
    for (vtkObject* o : { static_cast<vtkObject*>(convert.Get()),
           static_cast<vtkObject*>(convert->GetExecutive()) })
    {
      o->AddObserver(vtkCommand::ErrorEvent, messages);
      o->AddObserver(vtkCommand::WarningEvent, messages);
    }
    convert->Update();
    if (!messages->Error.empty())
    {
      vtkErrorMacro("Input " << i << " (a plain vtkPolyData) could not be converted: "
                             << MessageBody(messages->Error));
      return false;
    }
    this->NumberOfDroppedSamples += convert->GetNumberOfDroppedPoints();
    r.OBuffer->ShallowCopy(convert->GetOutput());
  }
  return true;
}

void vtkMergeOBuffers::AssignSources(
  std::vector<MergeInput>& records, std::vector<std::string>& names)
{
  names.clear();
  for (size_t i = 0; i < records.size(); ++i)
  {
    MergeInput& r = records[i];
    r.FirstSource = static_cast<int>(names.size());
    r.NumberOfSources = 1;
    r.SourceIds = nullptr;
    vtkAbstractArray* given =
      r.OBuffer->GetPointData()->GetAbstractArray(vtkMergeOBuffers::SourceIdArrayName());
    auto* sourceNames = vtkStringArray::SafeDownCast(
      r.Original->GetFieldData()->GetAbstractArray(vtkMergeOBuffers::SourceNamesArrayName()));
    if (given)
    {
      auto* ids = vtkDataArray::SafeDownCast(given);
      double range[2] = { 0.0, -1.0 };
      const bool integral = ids && ids->GetNumberOfComponents() == 1 &&
        !IsFloating(ids->GetDataType());
      if (integral && ids->GetNumberOfTuples() > 0)
      {
        ids->GetRange(range, 0);
      }
      const double count = sourceNames ? static_cast<double>(sourceNames->GetNumberOfValues())
                                       : (range[1] >= range[0] ? range[1] + 1.0 : 1.0);
      if (integral && count >= 1.0 && count <= MaximumSourcesPerInput &&
        (range[1] < range[0] || (range[0] >= 0.0 && range[1] < count)))
      {
        r.SourceIds = ids;
        r.NumberOfSources = static_cast<int>(count);
      }
      else
      {
        vtkWarningMacro("Input " << i << " has a '" << vtkMergeOBuffers::SourceIdArrayName()
                                 << "' array that is not a valid source id (one integral "
                                    "component, values 0..count-1 of its SourceNames); it is "
                                    "ignored and the input is one source.");
      }
    }
    for (int s = 0; s < r.NumberOfSources; ++s)
    {
      std::string name;
      if (r.SourceIds)
      {
        name = sourceNames ? sourceNames->GetValue(s) : std::string();
      }
      else
      {
        name = this->GetInputName(static_cast<int>(i));
        if (name.empty())
        {
          name = FieldString(r.Original, vtkMergeOBuffers::InputNameArrayName());
        }
      }
      if (name.empty())
      {
        name = "Source " + std::to_string(names.size());
      }
      names.push_back(name);
    }
  }
  this->NumberOfSources = static_cast<int>(names.size());
}

vtkIdType vtkMergeOBuffers::PlaceSamples(std::vector<MergeInput>& records,
  const obuffer::Grid& grid, vtkOBufferBuilder* builder, std::vector<std::uint64_t>& keys,
  std::vector<double>& distances)
{
  // Ids in input order, then in each input's sample order: the builder keeps that order
  // inside a cell.
  vtkIdType total = 0;
  for (MergeInput& r : records)
  {
    r.FirstSample = total;
    r.NumberOfSamples = r.OBuffer->GetNumberOfSamples();
    total += r.NumberOfSamples;
  }
  builder->SetNumberOfSamples(total);
  const bool rule = this->CellRule != KEEP_ALL;
  keys.assign(rule ? static_cast<size_t>(total) : 0, obuffer::InvalidKey);
  distances.assign(rule ? static_cast<size_t>(total) : 0, 0.0);
  std::atomic<vtkIdType> dropped(0);
  for (const MergeInput& r : records)
  {
    obuffer::Grid in;
    r.OBuffer->GetGrid(in);
    std::int64_t shift[3] = { 0, 0, 0 };
    const bool aligned = AlignedShift(in, grid, shift);
    const vtkIdType first = r.FirstSample;
    ForEachSample(r.OBuffer, [&](vtkIdType s, const std::int64_t ijk[3], const double offset[3]) {
      std::int64_t p[3];
      double o[3];
      bool ok = true;
      if (aligned)
      {
        for (int a = 0; a < 3; ++a)
        {
          p[a] = ijk[a] + shift[a];
          o[a] = offset[a];
        }
      }
      else
      {
        double x[3];
        in.Position(ijk, offset, x);
        ok = grid.Locate(x, p, o);
      }
      const vtkIdType id = first + s;
      ok = ok && builder->SetSample(id, p, o);
      if (!ok)
      {
        ++dropped;
      }
      else if (rule)
      {
        keys[static_cast<size_t>(id)] = grid.SortKey(p);
        distances[static_cast<size_t>(id)] = StoredDistance2(o, grid.BitsPerAxis);
      }
    });
  }
  this->NumberOfDroppedSamples += dropped.load();
  return total - dropped.load();
}

void vtkMergeOBuffers::ApplyCellRule(const std::vector<MergeInput>& records,
  const std::vector<std::uint64_t>& keys, const std::vector<double>& distances,
  vtkOBufferBuilder* builder)
{
  // (cell, id) of every placed sample, sorted: a total order, so any sort gives the same.
  std::vector<std::pair<std::uint64_t, vtkIdType>> order;
  order.reserve(keys.size());
  for (size_t id = 0; id < keys.size(); ++id)
  {
    if (keys[id] != obuffer::InvalidKey)
    {
      order.emplace_back(keys[id], static_cast<vtkIdType>(id));
    }
  }
  vtkSMPTools::Sort(order.begin(), order.end());
  const vtkIdType m = static_cast<vtkIdType>(order.size());
  std::vector<unsigned char> removed(keys.size(), 0);
  const bool byPriority = this->CellRule == KEEP_BY_PRIORITY;

  // One cell's samples [s, e): ids ascend, so each input's samples are one segment.
  auto resolve = [&](vtkIdType s, vtkIdType e) {
    const size_t firstInput = InputOf(records, order[s].second);
    if (InputOf(records, order[e - 1].second) == firstInput)
    {
      return; // one input: its samples are never thinned
    }
    struct Segment
    {
      size_t Input;
      vtkIdType Begin, End;
      double Nearest;
    };
    std::vector<Segment> segments;
    for (vtkIdType k = s; k < e; ++k)
    {
      const size_t input = InputOf(records, order[k].second);
      const double d = distances[static_cast<size_t>(order[k].second)];
      if (segments.empty() || segments.back().Input != input)
      {
        segments.push_back(Segment{ input, k, k + 1, d });
      }
      else
      {
        segments.back().End = k + 1;
        segments.back().Nearest = std::min(segments.back().Nearest, d);
      }
    }
    double best = -std::numeric_limits<double>::infinity();
    for (const Segment& g : segments)
    {
      best = byPriority ? std::max(best, records[g.Input].Priority) : best;
    }
    double nearest = std::numeric_limits<double>::infinity();
    for (const Segment& g : segments)
    {
      if (!byPriority || records[g.Input].Priority == best)
      {
        nearest = std::min(nearest, g.Nearest);
      }
    }
    for (const Segment& g : segments)
    {
      const bool wins =
        (!byPriority || records[g.Input].Priority == best) && g.Nearest == nearest;
      for (vtkIdType k = g.Begin; k < g.End && !wins; ++k)
      {
        removed[static_cast<size_t>(order[k].second)] = 1;
      }
    }
  };
  // Each cell is resolved by the chunk where it starts.
  vtkSMPTools::For(0, m, [&](vtkIdType b, vtkIdType e) {
    vtkIdType s = b;
    while (s < e && s > 0 && order[s].first == order[s - 1].first)
    {
      ++s;
    }
    while (s < e)
    {
      vtkIdType r = s + 1;
      while (r < m && order[r].first == order[s].first)
      {
        ++r;
      }
      resolve(s, r);
      s = r;
    }
  });
  for (size_t id = 0; id < removed.size(); ++id)
  {
    if (removed[id])
    {
      builder->DeleteSample(static_cast<vtkIdType>(id));
      ++this->NumberOfRemovedSamples;
    }
  }
}

bool vtkMergeOBuffers::MergeAttributes(const std::vector<MergeInput>& records,
  vtkOBufferBuilder* builder, std::vector<std::string>& arrayNames, std::vector<unsigned char>& has)
{
  vtkPointData* sampleData = builder->GetSampleData();
  const vtkIdType total = builder->GetNumberOfSamples();

  // Source ids.
  vtkNew<vtkIntArray> sourceIds;
  sourceIds->SetName(SourceIdArrayName());
  obuffer::AllocateBulkTuples(sourceIds.GetPointer(), total);
  for (const MergeInput& r : records)
  {
    int* out = total > 0 ? sourceIds->GetPointer(0) + r.FirstSample : nullptr;
    vtkSMPTools::For(0, r.NumberOfSamples, [&](vtkIdType b, vtkIdType e) {
      for (vtkIdType k = b; k < e; ++k)
      {
        out[k] = r.FirstSource +
          (r.SourceIds ? static_cast<int>(r.SourceIds->GetComponent(k, 0)) : 0);
      }
    });
  }
  sampleData->AddArray(sourceIds);

  // The union of the attributes, by name, in the order of first appearance.
  std::vector<std::string> order;
  std::map<std::string, std::vector<std::pair<size_t, vtkDataArray*>>> byName;
  std::set<std::string> warned;
  for (size_t i = 0; i < records.size(); ++i)
  {
    vtkPointData* pd = records[i].OBuffer->GetPointData();
    for (int k = 0; k < pd->GetNumberOfArrays(); ++k)
    {
      vtkAbstractArray* a = pd->GetAbstractArray(k);
      const char* name = a ? a->GetName() : nullptr;
      if (!name || !*name || vtkOBuffer::IsStructurePointArrayName(name) ||
        std::string(name) == SourceIdArrayName())
      {
        continue;
      }
      auto* data = vtkDataArray::SafeDownCast(a);
      if (!data)
      {
        if (warned.insert(name).second)
        {
          vtkWarningMacro("Point array '" << name << "' is not numeric and is not merged.");
        }
        continue;
      }
      auto& list = byName[name];
      if (list.empty())
      {
        order.push_back(name);
      }
      list.emplace_back(i, data);
    }
  }
  arrayNames.clear();
  std::vector<std::vector<std::pair<size_t, vtkDataArray*>>*> kept;
  for (const std::string& name : order)
  {
    auto& list = byName[name];
    const int components = list.front().second->GetNumberOfComponents();
    const bool agree = std::all_of(list.begin(), list.end(),
      [&](const std::pair<size_t, vtkDataArray*>& e) {
        return e.second->GetNumberOfComponents() == components;
      });
    if (!agree)
    {
      vtkWarningMacro("Point array '" << name
                                      << "' has different numbers of components in different "
                                         "inputs and is not merged.");
      continue;
    }
    std::vector<vtkDataArray*> arrays;
    for (auto& e : list)
    {
      arrays.push_back(e.second);
    }
    const int type = CommonType(arrays);
    vtkSmartPointer<vtkDataArray> out = vtk::TakeSmartPointer(vtkDataArray::CreateDataArray(type));
    out->SetName(name.c_str());
    out->SetNumberOfComponents(components);
    for (int c = 0; c < components; ++c)
    {
      for (vtkDataArray* a : arrays)
      {
        if (a->GetComponentName(c))
        {
          out->SetComponentName(c, a->GetComponentName(c));
          break;
        }
      }
    }
    obuffer::AllocateBulkTuples(out.Get(), total);
    // The inputs that have the array copy theirs; the samples of the others get NaN (0 for
    // integers), written by the threads and only there.
    std::vector<char> supplies(records.size(), 0);
    for (auto& e : list)
    {
      const MergeInput& r = records[e.first];
      supplies[e.first] = 1;
      if (r.NumberOfSamples > 0)
      {
        out->InsertTuples(r.FirstSample, r.NumberOfSamples, 0, e.second);
      }
    }
    const double missing = IsFloating(type) ? std::numeric_limits<double>::quiet_NaN() : 0.0;
    for (size_t k = 0; k < records.size(); ++k)
    {
      const MergeInput& r = records[k];
      if (supplies[k] || r.NumberOfSamples == 0)
      {
        continue;
      }
      vtkSMPTools::For(r.FirstSample, r.FirstSample + r.NumberOfSamples,
        [&](vtkIdType begin, vtkIdType end) {
          for (vtkIdType t = begin; t < end; ++t)
          {
            for (int c = 0; c < components; ++c)
            {
              out->SetComponent(t, c, missing);
            }
          }
        });
    }
    sampleData->AddArray(out);
    arrayNames.push_back(name);
    kept.push_back(&list);
  }

  // Which source supplied which array: sources x arrays.
  const size_t na = arrayNames.size();
  has.assign(static_cast<size_t>(this->NumberOfSources) * na, 0);
  for (size_t k = 0; k < na; ++k)
  {
    for (auto& e : *kept[k])
    {
      const MergeInput& r = records[e.first];
      auto* given = r.SourceIds
        ? vtkUnsignedCharArray::SafeDownCast(
            r.Original->GetFieldData()->GetAbstractArray(SourceHasArrayArrayName()))
        : nullptr;
      int column = -1;
      for (int c = 0; given && given->GetNumberOfTuples() == r.NumberOfSources &&
           c < given->GetNumberOfComponents();
           ++c)
      {
        const char* cn = given->GetComponentName(c);
        column = (cn && arrayNames[k] == cn) ? c : column;
      }
      for (int s = 0; s < r.NumberOfSources; ++s)
      {
        const bool supplied = column < 0 || given->GetTypedComponent(s, column) != 0;
        has[static_cast<size_t>(r.FirstSource + s) * na + k] = supplied ? 1 : 0;
      }
    }
  }

  // Active attributes: those of the first input that has one of the type.
  for (int t = 0; t < vtkDataSetAttributes::NUM_ATTRIBUTES; ++t)
  {
    for (const MergeInput& r : records)
    {
      vtkAbstractArray* active = r.OBuffer->GetPointData()->GetAbstractAttribute(t);
      if (active && active->GetName() && sampleData->GetAbstractArray(active->GetName()) &&
        sampleData->SetActiveAttribute(active->GetName(), t) >= 0)
      {
        break;
      }
    }
  }
  if (!sampleData->GetNormals() && sampleData->GetArray("Normals") &&
    sampleData->GetArray("Normals")->GetNumberOfComponents() == 3)
  {
    sampleData->SetActiveNormals("Normals");
  }
  return true;
}

void vtkMergeOBuffers::AddSourceFieldData(vtkOBuffer* output,
  const std::vector<std::string>& names, const std::vector<std::string>& arrayNames,
  const std::vector<unsigned char>& has)
{
  vtkNew<vtkStringArray> sourceNames;
  sourceNames->SetName(SourceNamesArrayName());
  sourceNames->SetNumberOfValues(static_cast<vtkIdType>(names.size()));
  for (size_t s = 0; s < names.size(); ++s)
  {
    sourceNames->SetValue(static_cast<vtkIdType>(s), names[s]);
  }
  output->GetFieldData()->AddArray(sourceNames);
  if (arrayNames.empty())
  {
    return;
  }
  vtkNew<vtkUnsignedCharArray> table;
  table->SetName(SourceHasArrayArrayName());
  table->SetNumberOfComponents(static_cast<int>(arrayNames.size()));
  for (size_t k = 0; k < arrayNames.size(); ++k)
  {
    table->SetComponentName(static_cast<vtkIdType>(k), arrayNames[k].c_str());
  }
  table->SetNumberOfTuples(static_cast<vtkIdType>(names.size()));
  std::copy(has.begin(), has.end(), table->GetPointer(0));
  output->GetFieldData()->AddArray(table);
}

void vtkMergeOBuffers::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "CellRule: " << this->GetCellRuleAsString() << "\n";
  os << indent << "InputPriorities:";
  for (const auto& p : this->InputPriorities)
  {
    os << " " << p.first << "=" << p.second;
  }
  os << (this->InputPriorities.empty() ? " (none: later inputs win)\n" : "\n");
  os << indent << "InputNames:";
  for (const auto& p : this->InputNames)
  {
    os << " " << p.first << "='" << p.second << "'";
  }
  os << "\n";
  os << indent << "GridInput: " << this->GridInput << "\n";
  os << indent << "Resolution: " << this->Resolution << "\n";
  os << indent << "Spacing: (" << this->Spacing[0] << ", " << this->Spacing[1] << ", "
     << this->Spacing[2] << ")\n";
  os << indent << "Bounds: (" << this->Bounds[0] << ", " << this->Bounds[1] << ", "
     << this->Bounds[2] << ", " << this->Bounds[3] << ", " << this->Bounds[4] << ", "
     << this->Bounds[5] << ")\n";
  os << indent << "BitsPerAxis: " << this->BitsPerAxis << "\n";
  os << indent << "ConversionMode: " << this->ConversionMode << "\n";
  os << indent << "NumberOfDroppedSamples: " << this->NumberOfDroppedSamples << "\n";
  os << indent << "NumberOfRemovedSamples: " << this->NumberOfRemovedSamples << "\n";
  os << indent << "NumberOfSources: " << this->NumberOfSources << "\n";
}
