// SPDX-License-Identifier: BSD-3-Clause
#include "vtkOBufferBuilder.h"

#include "OBufferPrefetch.h"
#include "OBufferRadixSort.h"

#include "OBufferGrid.h"
#include "vtkDataArray.h"
#include "vtkFloatArray.h"
#include "vtkIdList.h"
#include "vtkIdTypeArray.h"
#include "vtkOBuffer.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkSMPTools.h"
#include "vtkTypeInt64Array.h"
#include "vtkUnsignedCharArray.h"
#include "vtkUnsignedShortArray.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <type_traits>

vtkStandardNewMacro(vtkOBufferBuilder);

namespace
{
using obuffer::Prefetch;
/**
 * How a sample sorts. The render order is (key, id); ids are unique, so it is a total order and
 * the same on any number of threads.
 * - Packed: key in the high 32 bits of a uint64, id in the low 32 bits, so the value order is
 *   the render order; used when keys and ids fit in 32 bits (a 1024^3 grid needs 30 bits of
 *   key), and sorted in the builder's own key array, with one spare buffer.
 * - Wide: a 64-bit key and a 64-bit id, for larger grids.
 */
struct Packed
{
  using Element = std::uint64_t;
  static std::uint64_t Key(Element e) { return e >> 32; }
  static vtkIdType Id(Element e) { return static_cast<vtkIdType>(e & 0xffffffffu); }
};

struct Wide
{
  struct Element
  {
    std::uint64_t Key;
    std::uint64_t Id;
  };
  static std::uint64_t Key(const Element& e) { return e.Key; }
  static vtkIdType Id(const Element& e) { return static_cast<vtkIdType>(e.Id); }
  static Element Make(std::uint64_t key, vtkIdType id)
  {
    return Element{ key, static_cast<std::uint64_t>(id) };
  }
};

/// Chunks of the two-pass parallel loops below: a few per thread, none tiny. No result
/// depends on it.
vtkIdType ChunkCount(vtkIdType n)
{
  const vtkIdType threads = std::max(1, vtkSMPTools::GetEstimatedNumberOfThreads());
  return std::max<vtkIdType>(1, std::min<vtkIdType>(4 * threads, n / 32768));
}

inline vtkIdType ChunkBegin(vtkIdType n, vtkIdType chunks, vtkIdType c)
{
  return static_cast<vtkIdType>(static_cast<std::uint64_t>(n) * static_cast<std::uint64_t>(c) /
    static_cast<std::uint64_t>(chunks));
}

/// Run f(chunk, begin, end) on every chunk of [0, n), in parallel.
template <typename F>
void ForChunks(vtkIdType n, vtkIdType chunks, const F& f)
{
  vtkSMPTools::For(0, chunks, 1, [&](vtkIdType cb, vtkIdType ce) {
    for (vtkIdType c = cb; c < ce; ++c)
    {
      f(c, ChunkBegin(n, chunks, c), ChunkBegin(n, chunks, c + 1));
    }
  });
}

/// Exclusive prefix sum in place; returns the total.
vtkIdType ExclusiveScan(std::vector<vtkIdType>& v)
{
  vtkIdType total = 0;
  for (vtkIdType& x : v)
  {
    const vtkIdType c = x;
    x = total;
    total += c;
  }
  return total;
}

/**
 * How far ahead the gathers below ask for the tuple they will read: in render order the input
 * ids are scattered, and without it every read waits for memory.
 */
constexpr vtkIdType PrefetchDistance = 32;

/// dst[j] = src[id(j)] for tuples of Bytes bytes, in parallel.
template <size_t Bytes, typename IdOf>
void GatherFixed(const unsigned char* src, unsigned char* dst, vtkIdType m, const IdOf& id)
{
  vtkSMPTools::For(0, m, [&](vtkIdType b, vtkIdType e) {
    for (vtkIdType j = b; j < e; ++j)
    {
      if (j + PrefetchDistance < e)
      {
        Prefetch(src + static_cast<size_t>(id(j + PrefetchDistance)) * Bytes);
      }
      std::memcpy(
        dst + static_cast<size_t>(j) * Bytes, src + static_cast<size_t>(id(j)) * Bytes, Bytes);
    }
  });
}

template <typename IdOf>
void GatherTuples(
  const unsigned char* src, unsigned char* dst, size_t bytes, vtkIdType m, const IdOf& id)
{
  switch (bytes)
  {
    case 1:
      return GatherFixed<1>(src, dst, m, id);
    case 2:
      return GatherFixed<2>(src, dst, m, id);
    case 3:
      return GatherFixed<3>(src, dst, m, id);
    case 4:
      return GatherFixed<4>(src, dst, m, id);
    case 6:
      return GatherFixed<6>(src, dst, m, id);
    case 8:
      return GatherFixed<8>(src, dst, m, id);
    case 12:
      return GatherFixed<12>(src, dst, m, id);
    case 16:
      return GatherFixed<16>(src, dst, m, id);
    case 24:
      return GatherFixed<24>(src, dst, m, id);
    default:
      vtkSMPTools::For(0, m, [&](vtkIdType b, vtkIdType e) {
        for (vtkIdType j = b; j < e; ++j)
        {
          std::memcpy(dst + static_cast<size_t>(j) * bytes,
            src + static_cast<size_t>(id(j)) * bytes, bytes);
        }
      });
  }
}

/// Everything Finalize needs from the builder.
struct BuildInput
{
  const obuffer::Grid* Grid;
  obuffer::BulkVector<std::uint64_t>* Keys; // consumed: the packed sort reuses it
  const obuffer::BulkVector<std::uint16_t>* Quantized;
  const obuffer::BulkVector<float>* FloatOffsets;
  int CellRule;
  int MaximumLevel;
  vtkDataArray* Priority;
  vtkPointData* SampleData;
};

/**
 * Sort the valid samples into render order, keep one per cell unless the rule is KEEP_ALL, and
 * store the render form and the reordered attributes in `output`. Every step runs in parallel
 * and gives the same result on any number of threads: the sort is a stable sort of elements
 * made in id order, and every other step writes each output element from its own inputs.
 */
template <typename Traits>
bool BuildRenderForm(const BuildInput& in, vtkOBuffer* output, std::string& why)
{
  using Element = typename Traits::Element;
  const obuffer::Grid& g = *in.Grid;
  const int d = g.Dimension;
  obuffer::BulkVector<std::uint64_t>& keys = *in.Keys;
  const vtkIdType n = static_cast<vtkIdType>(keys.size());

  // 1. Count the valid samples, find the largest key, and whether the keys are in order
  //    already (a converter that visits the cells in key order): then nothing is sorted or
  //    moved.
  vtkIdType chunks = ChunkCount(n);
  std::vector<vtkIdType> counts(static_cast<size_t>(chunks));
  std::vector<std::uint64_t> largest(static_cast<size_t>(chunks), 0);
  std::vector<char> chunkInOrder(static_cast<size_t>(chunks), 1);
  ForChunks(n, chunks, [&](vtkIdType c, vtkIdType b, vtkIdType e) {
    vtkIdType count = 0;
    std::uint64_t top = 0;
    bool inOrder = b == 0 || keys[b - 1] <= keys[b];
    for (vtkIdType i = b; i < e; ++i)
    {
      if (keys[i] != obuffer::InvalidKey)
      {
        ++count;
        top = std::max(top, keys[i]);
      }
      inOrder = inOrder && (i + 1 == e || keys[i] <= keys[i + 1]);
    }
    counts[c] = count;
    largest[c] = top;
    chunkInOrder[c] = inOrder ? 1 : 0;
  });
  const vtkIdType valid = ExclusiveScan(counts);
  const std::uint64_t topKey = *std::max_element(largest.begin(), largest.end());
  // Invalid samples have the largest key, so in-order keys with all samples valid are sorted.
  const bool inOrder = valid == n &&
    std::all_of(chunkInOrder.begin(), chunkInOrder.end(), [](char c) { return c != 0; });

  // 2. The elements to sort, in id order, and a spare buffer (neither is touched beforehand:
  //    fresh pages are filled by the parallel loops).
  obuffer::BulkArray<Element> own;
  obuffer::BulkArray<Element> spare;
  Element* data = nullptr;
  vtkIdType count = 0;
  int keyBits = 0;
  if constexpr (std::is_same<Traits, Packed>::value)
  {
    // In place in the builder's keys; invalid samples get a key above every valid one, so
    // that they sort last.
    keyBits = obuffer::BitWidth(topKey + 1);
    const std::uint64_t sentinel = (std::uint64_t(1) << keyBits) - 1;
    data = keys.data();
    count = n;
    vtkSMPTools::For(0, n, [&](vtkIdType b, vtkIdType e) {
      for (vtkIdType i = b; i < e; ++i)
      {
        const std::uint64_t k = keys[i] == obuffer::InvalidKey ? sentinel : keys[i];
        keys[i] = (k << 32) | static_cast<std::uint64_t>(i);
      }
    });
  }
  else
  {
    keyBits = obuffer::BitWidth(topKey);
    own = obuffer::MakeBulkArray<Element>(static_cast<size_t>(std::max<vtkIdType>(valid, 1)));
    data = own.get();
    count = valid;
    ForChunks(n, chunks, [&](vtkIdType c, vtkIdType b, vtkIdType e) {
      Element* out = data + counts[c];
      for (vtkIdType i = b; i < e; ++i)
      {
        if (keys[i] != obuffer::InvalidKey)
        {
          *out++ = Traits::Make(keys[i], i);
        }
      }
    });
  }
  spare = obuffer::MakeBulkArray<Element>(static_cast<size_t>(std::max<vtkIdType>(count, 1)));

  // 3. Sort; the valid samples come first.
  Element* sorted = inOrder ? data
                            : obuffer::RadixSort(data, spare.get(), count, keyBits,
                                [](const Element& e) { return Traits::Key(e); });
  Element* other = sorted == data ? spare.get() : data;
  vtkIdType m = valid;

  // 4. One sample per cell, unless every sample is kept; the kept ones go to the other buffer.
  if (in.CellRule != vtkOBufferBuilder::KEEP_ALL && valid > 0)
  {
    const auto& quantized = *in.Quantized;
    const auto& floatOffsets = *in.FloatOffsets;
    // Squared distance of a sample to its grid point. Quantized offsets decode to
    // (2q + 1 - L) / 2L with L = 2^bits levels, so the squared distance is an integer over 4L^2
    // and comparing the integers is exactly comparing the decoded distances (which are exact
    // in double, too). Float offsets compare in double.
    const std::int64_t levels = std::int64_t(1) << g.BitsPerAxis;
    auto distance2 = [&](vtkIdType id) {
      const size_t v = static_cast<size_t>(id) * d;
      if (g.BitsPerAxis > 0)
      {
        std::int64_t r2 = 0;
        for (int a = 0; a < d; ++a)
        {
          const std::int64_t k = 2 * static_cast<std::int64_t>(quantized[v + a]) + 1 - levels;
          r2 += k * k;
        }
        return static_cast<double>(r2);
      }
      double r2 = 0.0;
      for (int a = 0; a < d; ++a)
      {
        const double o = floatOffsets[v + a];
        r2 += o * o;
      }
      return r2;
    };
    auto keyOf = [&](vtkIdType s) { return Traits::Key(sorted[s]); };
    // A run of equal keys belongs to the chunk where it starts.
    chunks = ChunkCount(valid);
    counts.assign(static_cast<size_t>(chunks), 0);
    ForChunks(valid, chunks, [&](vtkIdType c, vtkIdType b, vtkIdType e) {
      vtkIdType runs = 0;
      for (vtkIdType s = b; s < e; ++s)
      {
        runs += (s == 0 || keyOf(s) != keyOf(s - 1)) ? 1 : 0;
      }
      counts[c] = runs;
    });
    m = ExclusiveScan(counts);
    vtkDataArray* priority = in.Priority;
    const std::uint16_t* q = quantized.data();
    const float* f = floatOffsets.data();
    auto prefetch = [&](vtkIdType s) {
      if (s < valid)
      {
        const size_t v = static_cast<size_t>(Traits::Id(sorted[s])) * d;
        if (g.BitsPerAxis > 0)
        {
          Prefetch(q + v);
        }
        else
        {
          Prefetch(f + v);
        }
      }
    };
    ForChunks(valid, chunks, [&](vtkIdType c, vtkIdType b, vtkIdType e) {
      Element* out = other + counts[c];
      vtkIdType s = b;
      while (s < e && s > 0 && keyOf(s) == keyOf(s - 1))
      {
        ++s; // this run started in an earlier chunk
      }
      while (s < e)
      {
        prefetch(s + PrefetchDistance);
        vtkIdType best = s;
        vtkIdType bestId = Traits::Id(sorted[s]);
        double bestDistance = -1.0; // not computed yet
        double bestPriority = 0.0;
        bool hasBestPriority = false;
        vtkIdType r = s + 1;
        for (; r < valid && keyOf(r) == keyOf(s); ++r)
        {
          prefetch(r + PrefetchDistance);
          const vtkIdType a = Traits::Id(sorted[r]);
          if (priority)
          {
            const double pa = priority->GetComponent(a, 0);
            if (!hasBestPriority)
            {
              bestPriority = priority->GetComponent(bestId, 0);
              hasBestPriority = true;
            }
            if (pa != bestPriority)
            {
              if (pa > bestPriority)
              {
                best = r;
                bestId = a;
                bestPriority = pa;
                bestDistance = -1.0;
              }
              continue;
            }
          }
          const double da = distance2(a);
          if (bestDistance < 0.0)
          {
            bestDistance = distance2(bestId);
          }
          if (da < bestDistance)
          {
            best = r; // equal distance keeps the earlier, lower id; equal priority stays
            bestId = a;
            bestDistance = da;
          }
        }
        *out++ = sorted[best];
        s = r;
      }
    });
    sorted = other;
  }
  auto idOf = [sorted](vtkIdType j) { return Traits::Id(sorted[j]); };
  auto brickOf = [sorted](vtkIdType j)
  { return Traits::Key(sorted[j]) >> obuffer::LocalIndexBits; };

  // 5. Local indices.
  vtkNew<vtkUnsignedShortArray> local;
  obuffer::AllocateBulkTuples(local.GetPointer(), m);
  unsigned short* l = local->GetPointer(0);
  vtkSMPTools::For(0, m, [&](vtkIdType b, vtkIdType e) {
    for (vtkIdType j = b; j < e; ++j)
    {
      l[j] = static_cast<unsigned short>(Traits::Key(sorted[j]) & obuffer::LocalIndexMask);
    }
  });

  // 6. Brick table: an entry where the brick changes.
  chunks = ChunkCount(m);
  counts.assign(static_cast<size_t>(chunks), 0);
  ForChunks(m, chunks, [&](vtkIdType c, vtkIdType b, vtkIdType e) {
    vtkIdType starts = 0;
    for (vtkIdType j = b; j < e; ++j)
    {
      starts += (j == 0 || brickOf(j) != brickOf(j - 1)) ? 1 : 0;
    }
    counts[c] = starts;
  });
  const vtkIdType nb = ExclusiveScan(counts);
  vtkNew<vtkTypeInt64Array> brickKeys;
  brickKeys->SetNumberOfTuples(nb);
  vtkNew<vtkIdTypeArray> brickStarts;
  brickStarts->SetNumberOfTuples(nb + 1);
  vtkTypeInt64* bk = brickKeys->GetPointer(0);
  vtkIdType* bs = brickStarts->GetPointer(0);
  ForChunks(m, chunks, [&](vtkIdType c, vtkIdType b, vtkIdType e) {
    vtkIdType k = counts[c];
    for (vtkIdType j = b; j < e; ++j)
    {
      if (j == 0 || brickOf(j) != brickOf(j - 1))
      {
        bk[k] = static_cast<vtkTypeInt64>(brickOf(j));
        bs[k] = j;
        ++k;
      }
    }
  });
  bs[nb] = m;

  // 7. Offsets in render order.
  vtkSmartPointer<vtkDataArray> offsets;
  if (g.BitsPerAxis == 0)
  {
    auto floats = vtkSmartPointer<vtkFloatArray>::New();
    floats->SetNumberOfComponents(d);
    obuffer::AllocateBulkTuples(floats.Get(), m);
    if (m > 0)
    {
      GatherTuples(reinterpret_cast<const unsigned char*>(in.FloatOffsets->data()),
        reinterpret_cast<unsigned char*>(floats->GetPointer(0)), sizeof(float) * d, m, idOf);
    }
    offsets = floats;
  }
  else if (obuffer::SampleBits(g.BitsPerAxis, in.MaximumLevel) <= 8)
  {
    auto bytes = vtkSmartPointer<vtkUnsignedCharArray>::New();
    bytes->SetNumberOfComponents(d);
    obuffer::AllocateBulkTuples(bytes.Get(), m);
    const std::uint16_t* q = in.Quantized->data();
    unsigned char* o = bytes->GetPointer(0);
    vtkSMPTools::For(0, m, [&](vtkIdType b, vtkIdType e) {
      for (vtkIdType j = b; j < e; ++j)
      {
        if (j + PrefetchDistance < e)
        {
          Prefetch(q + static_cast<size_t>(idOf(j + PrefetchDistance)) * d);
        }
        const std::uint16_t* src = q + static_cast<size_t>(idOf(j)) * d;
        for (int a = 0; a < d; ++a)
        {
          o[static_cast<size_t>(j) * d + a] = static_cast<unsigned char>(src[a]);
        }
      }
    });
    offsets = bytes;
  }
  else
  {
    auto shorts = vtkSmartPointer<vtkUnsignedShortArray>::New();
    shorts->SetNumberOfComponents(d);
    obuffer::AllocateBulkTuples(shorts.Get(), m);
    if (m > 0)
    {
      GatherTuples(reinterpret_cast<const unsigned char*>(in.Quantized->data()),
        reinterpret_cast<unsigned char*>(shorts->GetPointer(0)), sizeof(std::uint16_t) * d, m,
        idOf);
    }
    offsets = shorts;
  }

  // 8. Attributes in render order; active attributes keep their roles.
  vtkPointData* inPD = in.SampleData;
  vtkPointData* outPD = output->GetPointData();
  vtkSmartPointer<vtkIdList> ids; // only for arrays without a plain contiguous layout
  for (int i = 0; i < inPD->GetNumberOfArrays(); ++i)
  {
    vtkAbstractArray* a = inPD->GetAbstractArray(i);
    if (inOrder && m == n)
    {
      outPD->AddArray(a); // already in render order: shared (the builder lets go of it)
      continue;
    }
    vtkSmartPointer<vtkAbstractArray> out = vtk::TakeSmartPointer(a->NewInstance());
    out->SetName(a->GetName());
    out->SetNumberOfComponents(a->GetNumberOfComponents());
    obuffer::AllocateBulkTuples(out.Get(), m);
    if (a->GetArrayType() == vtkAbstractArray::AoSDataArrayTemplate &&
      out->GetArrayType() == vtkAbstractArray::AoSDataArrayTemplate && a->GetDataTypeSize() > 0)
    {
      const size_t tupleBytes = static_cast<size_t>(a->GetDataTypeSize()) *
        static_cast<size_t>(a->GetNumberOfComponents());
      if (m > 0 && tupleBytes > 0)
      {
        GatherTuples(static_cast<const unsigned char*>(a->GetVoidPointer(0)),
          static_cast<unsigned char*>(out->GetVoidPointer(0)), tupleBytes, m, idOf);
      }
      out->Modified();
    }
    else
    {
      if (!ids)
      {
        ids = vtkSmartPointer<vtkIdList>::New();
        ids->SetNumberOfIds(m);
        vtkIdType* p = ids->GetPointer(0);
        vtkSMPTools::For(0, m, [&](vtkIdType b, vtkIdType e) {
          for (vtkIdType j = b; j < e; ++j)
          {
            p[j] = idOf(j);
          }
        });
      }
      a->GetTuples(ids, out);
    }
    outPD->AddArray(out);
  }
  for (int t = 0; t < vtkDataSetAttributes::NUM_ATTRIBUTES; ++t)
  {
    vtkAbstractArray* active = inPD->GetAbstractAttribute(t);
    if (active && active->GetName())
    {
      outPD->SetActiveAttribute(active->GetName(), t);
    }
  }
  // The sort buffers go before the structure is checked.
  own.reset();
  spare.reset();
  return output->SetStructure(g, offsets, local, brickKeys, brickStarts, &why);
}
} // namespace

vtkOBufferBuilder::vtkOBufferBuilder()
  : Grid(new obuffer::Grid)
  , SampleData(vtkSmartPointer<vtkPointData>::New())
{
}

vtkOBufferBuilder::~vtkOBufferBuilder()
{
  delete this->Grid;
  this->SetPriorityArrayName(nullptr);
}

void vtkOBufferBuilder::Reset()
{
  obuffer::BulkVector<std::uint64_t>().swap(this->Keys);
  obuffer::BulkVector<std::uint16_t>().swap(this->Quantized);
  obuffer::BulkVector<float>().swap(this->FloatOffsets);
  this->SampleData = vtkSmartPointer<vtkPointData>::New();
  this->ResizeLevels(0);
}

void vtkOBufferBuilder::ResizeLevels(vtkIdType n)
{
  if (this->MaximumLevel == 0)
  {
    this->SampleData->RemoveArray(vtkOBuffer::LevelsArrayName());
    return;
  }
  auto* levels = vtkUnsignedCharArray::SafeDownCast(
    this->SampleData->GetAbstractArray(vtkOBuffer::LevelsArrayName()));
  if (!levels)
  {
    vtkNew<vtkUnsignedCharArray> created;
    created->SetName(vtkOBuffer::LevelsArrayName());
    this->SampleData->AddArray(created);
    levels = created;
  }
  const vtkIdType old = levels->GetNumberOfTuples();
  levels->Resize(n);
  levels->SetNumberOfTuples(n);
  for (vtkIdType i = old; i < n; ++i)
  {
    levels->SetValue(i, 0);
  }
}

bool vtkOBufferBuilder::SetGrid(const obuffer::Grid& grid)
{
  this->Reset();
  if (const char* bad = grid.Validate(); *bad)
  {
    vtkErrorMacro("Invalid base grid: " << bad);
    this->HasGrid = false;
    return false;
  }
  *this->Grid = grid;
  this->HasGrid = true;
  this->Modified();
  return true;
}

bool vtkOBufferBuilder::SetGrid(const double origin[3], const double spacing[3],
  const int dimensions[3], int dimension, int bitsPerAxis)
{
  obuffer::Grid grid;
  for (int a = 0; a < 3; ++a)
  {
    grid.Origin[a] = origin[a];
    grid.Spacing[a] = spacing[a];
    grid.Dimensions[a] = dimensions[a];
  }
  grid.Dimension = dimension;
  grid.BitsPerAxis = bitsPerAxis;
  return this->SetGrid(grid);
}

vtkPointData* vtkOBufferBuilder::GetSampleData()
{
  return this->SampleData;
}

void vtkOBufferBuilder::SetNumberOfSamples(vtkIdType n)
{
  const int d = this->Grid->Dimension;
  obuffer::AssignInParallel(this->Keys, static_cast<size_t>(n), obuffer::InvalidKey);
  this->ResizeLevels(n);
  if (this->Grid->BitsPerAxis > 0)
  {
    obuffer::AssignInParallel(this->Quantized, static_cast<size_t>(n) * d, std::uint16_t(0));
  }
  else
  {
    obuffer::AssignInParallel(this->FloatOffsets, static_cast<size_t>(n) * d, 0.0f);
  }
}

bool vtkOBufferBuilder::SetSample(vtkIdType id, const std::int64_t ijk[3], const double offset[3])
{
  return this->SetSample(id, ijk, offset, 0);
}

void vtkOBufferBuilder::SetMaximumLevel(int level)
{
  level = std::max(0, std::min(obuffer::MaximumLevel, level));
  if (level == this->MaximumLevel)
  {
    return;
  }
  this->MaximumLevel = level;
  // The levels travel with the samples as an attribute, reordered by Finalize like the others.
  this->ResizeLevels(this->GetNumberOfSamples());
  this->Modified();
}

bool vtkOBufferBuilder::SetSample(
  vtkIdType id, const std::int64_t ijk[3], const double offset[3], int level)
{
  const obuffer::Grid& g = *this->Grid;
  if (level < 0 || level > this->MaximumLevel)
  {
    this->Keys[id] = obuffer::InvalidKey;
    return false;
  }
  for (int a = 0; a < g.Dimension; ++a)
  {
    if (ijk[a] < 0 || ijk[a] >= g.Dimensions[a] || !(std::fabs(offset[a]) <= 0.5))
    {
      this->Keys[id] = obuffer::InvalidKey;
      return false;
    }
  }
  this->StoreSample(id, ijk, offset, level);
  return true;
}

void vtkOBufferBuilder::StoreSample(
  vtkIdType id, const std::int64_t ijk[3], const double offset[3], int level)
{
  const obuffer::Grid& g = *this->Grid;
  this->Keys[id] = g.SortKey(ijk);
  if (this->MaximumLevel > 0)
  {
    static_cast<vtkUnsignedCharArray*>(
      this->SampleData->GetAbstractArray(vtkOBuffer::LevelsArrayName()))
      ->SetValue(id, static_cast<unsigned char>(level));
  }
  const size_t base = static_cast<size_t>(id) * g.Dimension;
  if (g.BitsPerAxis > 0)
  {
    const int bits = obuffer::SampleBits(g.BitsPerAxis, level);
    for (int a = 0; a < g.Dimension; ++a)
    {
      this->Quantized[base + a] =
        static_cast<std::uint16_t>(obuffer::QuantizeOffset(offset[a], bits));
    }
  }
  else
  {
    for (int a = 0; a < g.Dimension; ++a)
    {
      this->FloatOffsets[base + a] = obuffer::ClampFloatOffset(offset[a]);
    }
  }
}

bool vtkOBufferBuilder::SetSample(vtkIdType id, const double x[3])
{
  std::int64_t ijk[3];
  double offset[3];
  if (!this->Grid->Locate(x, ijk, offset))
  {
    this->Keys[id] = obuffer::InvalidKey;
    return false;
  }
  this->StoreSample(id, ijk, offset, 0); // Locate's grid point and offset are in range
  return true;
}

vtkIdType vtkOBufferBuilder::InsertNextSample(const double x[3])
{
  if (!this->HasGrid)
  {
    vtkErrorMacro("SetGrid must come before inserting samples.");
    return -1;
  }
  std::int64_t ijk[3];
  double offset[3];
  if (!this->Grid->Locate(x, ijk, offset))
  {
    return -1;
  }
  const vtkIdType id = this->GetNumberOfSamples();
  this->SetNumberOfSamplesKeeping(id + 1);
  this->SetSample(id, ijk, offset);
  return id;
}

vtkIdType vtkOBufferBuilder::InsertNextSample(const int ijk[3], const double offset[3])
{
  if (!this->HasGrid)
  {
    vtkErrorMacro("SetGrid must come before inserting samples.");
    return -1;
  }
  const std::int64_t p[3] = { ijk[0], ijk[1], ijk[2] };
  const vtkIdType id = this->GetNumberOfSamples();
  this->SetNumberOfSamplesKeeping(id + 1);
  if (!this->SetSample(id, p, offset))
  {
    this->SetNumberOfSamplesKeeping(id);
    return -1;
  }
  return id;
}

void vtkOBufferBuilder::SetNumberOfSamplesKeeping(vtkIdType n)
{
  const int d = this->Grid->Dimension;
  this->Keys.resize(static_cast<size_t>(n), obuffer::InvalidKey);
  this->ResizeLevels(n);
  if (this->Grid->BitsPerAxis > 0)
  {
    this->Quantized.resize(static_cast<size_t>(n) * d, 0);
  }
  else
  {
    this->FloatOffsets.resize(static_cast<size_t>(n) * d, 0.0f);
  }
}

void vtkOBufferBuilder::DeleteSample(vtkIdType id)
{
  if (id >= 0 && id < this->GetNumberOfSamples())
  {
    this->Keys[id] = obuffer::InvalidKey;
  }
}

bool vtkOBufferBuilder::Finalize(vtkOBuffer* output)
{
  if (!output)
  {
    vtkErrorMacro("No output O-buffer.");
    return false;
  }
  output->Initialize();
  if (!this->HasGrid)
  {
    vtkErrorMacro("SetGrid must come before Finalize.");
    return false;
  }
  const obuffer::Grid& g = *this->Grid;
  const vtkIdType n = this->GetNumberOfSamples();
  vtkPointData* inPD = this->SampleData;
  for (int i = 0; i < inPD->GetNumberOfArrays(); ++i)
  {
    if (inPD->GetAbstractArray(i)->GetNumberOfTuples() != n)
    {
      vtkErrorMacro("Sample attribute '"
        << (inPD->GetArrayName(i) ? inPD->GetArrayName(i) : "") << "' has "
        << inPD->GetAbstractArray(i)->GetNumberOfTuples() << " tuples for " << n << " samples.");
      return false;
    }
  }
  vtkDataArray* priority = nullptr;
  if (this->CellRule == KEEP_HIGHEST_PRIORITY)
  {
    priority = this->PriorityArrayName ? inPD->GetArray(this->PriorityArrayName) : nullptr;
    if (!priority)
    {
      vtkErrorMacro("CellRule KEEP_HIGHEST_PRIORITY needs the sample array PriorityArrayName.");
      return false;
    }
  }

  // Packed 32-bit keys and ids when they fit (keys below 2^32 - 1, so that invalid samples can
  // take a key above them all): half the memory traffic of the wide form.
  const std::uint64_t largestKey =
    ((static_cast<std::uint64_t>(g.NumberOfBricks()) - 1) << obuffer::LocalIndexBits) |
    obuffer::LocalIndexMask;
  if (this->MaximumLevel > 0 && this->CellRule != KEEP_ALL)
  {
    vtkErrorMacro("An adaptive O-buffer keeps every sample: use CellRule KEEP_ALL.");
    return false;
  }
  // The offsets' type follows the largest level a kept sample has (a file written and read back
  // then has the same arrays).
  int largestLevel = 0;
  if (auto* levels = vtkUnsignedCharArray::SafeDownCast(
        inPD->GetAbstractArray(vtkOBuffer::LevelsArrayName())))
  {
    for (vtkIdType i = 0; i < n; ++i)
    {
      if (this->Keys[static_cast<size_t>(i)] != obuffer::InvalidKey)
      {
        largestLevel = std::max(largestLevel, static_cast<int>(levels->GetValue(i)));
      }
    }
  }
  const BuildInput in{ this->Grid, &this->Keys, &this->Quantized, &this->FloatOffsets,
    this->CellRule, largestLevel, priority, inPD };
  std::string why;
  const bool ok = largestKey < 0xffffffffull && n <= 0xffffffffll
    ? BuildRenderForm<Packed>(in, output, why)
    : BuildRenderForm<Wide>(in, output, why);
  if (!ok)
  {
    vtkErrorMacro("Internal error, the render form is inconsistent: " << why);
    output->Initialize();
    this->Reset();
    return false;
  }
  this->Reset();
  return true;
}

void vtkOBufferBuilder::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "HasGrid: " << this->HasGrid << "\n";
  os << indent << "NumberOfSamples: " << this->GetNumberOfSamples() << "\n";
  os << indent << "CellRule: " << this->CellRule << "\n";
  os << indent << "PriorityArrayName: "
     << (this->PriorityArrayName ? this->PriorityArrayName : "(none)") << "\n";
}
