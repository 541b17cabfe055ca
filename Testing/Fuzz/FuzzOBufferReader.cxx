// SPDX-License-Identifier: BSD-3-Clause
/**
 * libFuzzer target of vtkOBufferReader: the input bytes are the .obuf image, read from memory.
 *
 * Two modes, chosen by the input itself so that a crash reproduces from its file alone:
 * - plain: the bytes go to the reader as they are (the CRCs stop most mutations early);
 * - fixup: when the header's flags carry FuzzFixupFlag (bit 31, which no real file has), the
 *   harness clears it and recomputes the header and section CRCs first, so that mutations of
 *   the counts, sizes and payloads reach the structural checks. The seed corpus holds every
 *   seed in both modes.
 *
 * What must hold for every input (else the harness aborts, and libFuzzer reports it):
 * - a failed read gives an error message and an empty output;
 * - a successful read gives an output with the O-buffer structure, one attribute tuple per
 *   sample, and writing it and reading that back gives the same arrays, bit for bit.
 * Crashes, sanitizer reports, leaks, timeouts and allocations past -rss_limit_mb/-malloc_limit_mb
 * are libFuzzer's to report.
 *
 * Run (see Testing/Fuzz/CMakeLists.txt for the ctest entry):
 *   MakeOBufferSeeds seeds/ && FuzzOBufferReader -max_len=65536 -rss_limit_mb=2048 \
 *     corpus/ seeds/ Testing/Data/Corrupt/
 * Reproduce one input: FuzzOBufferReader crash-<sha1>
 */
#include "OBufferFileEditing.h"
#include "vtkAbstractArray.h"
#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkNew.h"
#include "vtkOBuffer.h"
#include "vtkOBufferReader.h"
#include "vtkOBufferWriter.h"
#include "vtkObject.h"
#include "vtkPointData.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace
{
[[noreturn]] void Violated(const char* what, const std::string& detail = std::string())
{
  std::fprintf(stderr, "FuzzOBufferReader: invariant violated: %s %s\n", what, detail.c_str());
  std::abort();
}

bool IsEmpty(vtkOBuffer* output)
{
  return output->GetNumberOfPoints() == 0 && output->GetPointData()->GetNumberOfArrays() == 0 &&
    output->GetFieldData()->GetNumberOfArrays() == 0 && output->GetNumberOfCells() == 0;
}

bool SameArray(vtkAbstractArray* a, vtkAbstractArray* b)
{
  if (!a || !b || a->GetDataType() != b->GetDataType() ||
    a->GetNumberOfComponents() != b->GetNumberOfComponents() ||
    a->GetNumberOfTuples() != b->GetNumberOfTuples())
  {
    return false;
  }
  const size_t bytes = static_cast<size_t>(a->GetNumberOfValues()) *
    static_cast<size_t>(a->GetDataTypeSize());
  return bytes == 0 || std::memcmp(a->GetVoidPointer(0), b->GetVoidPointer(0), bytes) == 0;
}

bool SameArrays(vtkFieldData* a, vtkFieldData* b)
{
  if (a->GetNumberOfArrays() != b->GetNumberOfArrays())
  {
    return false;
  }
  for (int i = 0; i < a->GetNumberOfArrays(); ++i)
  {
    vtkAbstractArray* x = a->GetAbstractArray(i);
    if (!x->GetName() || !SameArray(x, b->GetAbstractArray(x->GetName())))
    {
      return false;
    }
  }
  return true;
}

void CheckGoodRead(vtkOBuffer* output)
{
  std::string why;
  if (!vtkOBuffer::HasOBufferStructure(output, &why))
  {
    Violated("a successful read lacks the O-buffer structure:", why);
  }
  vtkPointData* pd = output->GetPointData();
  for (int i = 0; i < pd->GetNumberOfArrays(); ++i)
  {
    if (pd->GetAbstractArray(i)->GetNumberOfTuples() != output->GetNumberOfSamples())
    {
      Violated("an attribute does not have one tuple per sample");
    }
  }
  // Positions decode to finite points, and the cell lookup finds every sample in its cell.
  const vtkIdType n = output->GetNumberOfSamples();
  if (n > 0)
  {
    double bounds[6];
    output->GetBounds(bounds);
    for (double b : bounds)
    {
      if (!std::isfinite(b))
      {
        Violated("a sample position is not finite");
      }
    }
    // ... and inside the grid's box (OBufferGrid.h), up to round-off.
    const double* origin = output->GetOrigin();
    const double* spacing = output->GetSpacing();
    const int* dims = output->GetDimensions();
    for (int a = 0; a < output->GetDimension(); ++a)
    {
      const double lo = origin[a] - 0.5 * spacing[a];
      const double hi = origin[a] + (dims[a] - 0.5) * spacing[a];
      const double slack = 1e-9 * (std::fabs(lo) + std::fabs(hi)) + 1e-300;
      if (bounds[2 * a] < lo - slack || bounds[2 * a + 1] > hi + slack)
      {
        Violated("a sample lies outside the grid's box");
      }
    }
  }
  for (vtkIdType i = 0; i < n; i += 1 + n / 64)
  {
    int ijk[3];
    vtkIdType range[2];
    output->GetSampleGridPoint(i, ijk);
    if (!output->FindCellSamples(ijk, range) || i < range[0] || i >= range[1])
    {
      Violated("FindCellSamples misses a sample in its own cell");
    }
  }
  // What the reader accepted, the writer writes, and reading that back gives the same arrays.
  vtkNew<vtkOBufferWriter> writer;
  writer->SetInputData(output);
  writer->WriteToOutputStringOn();
  writer->SetCompressionLevel(1);
  if (!writer->Write() || writer->GetOutputString().empty())
  {
    Violated("the writer refused what the reader accepted");
  }
  vtkNew<vtkOBufferReader> again;
  again->ReadFromInputStringOn();
  again->SetInputString(writer->GetOutputString());
  again->Update();
  vtkOBuffer* copy = again->GetOBufferOutput();
  if (*again->GetLastError())
  {
    Violated("the rewritten file does not read:", again->GetLastError());
  }
  if (!SameArrays(output->GetPointData(), copy->GetPointData()) ||
    !SameArrays(output->GetFieldData(), copy->GetFieldData()))
  {
    Violated("write + read changed the arrays");
  }
  for (int t = 0; t < vtkDataSetAttributes::NUM_ATTRIBUTES; ++t)
  {
    vtkAbstractArray* x = output->GetPointData()->GetAbstractAttribute(t);
    vtkAbstractArray* y = copy->GetPointData()->GetAbstractAttribute(t);
    if ((x == nullptr) != (y == nullptr) || (x && std::strcmp(x->GetName(), y->GetName()) != 0))
    {
      Violated("write + read changed the active attributes");
    }
  }
}
} // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***)
{
  vtkObject::GlobalWarningDisplayOff(); // the reader's error messages would flood the log
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size)
{
  std::string bytes(reinterpret_cast<const char*>(data), size);
  obuffer_test::ApplyFuzzFixup(bytes);

  vtkNew<vtkOBufferReader> reader;
  reader->ReadFromInputStringOn();
  reader->SetInputString(bytes);
  reader->Update();
  vtkOBuffer* output = reader->GetOBufferOutput();
  if (!output)
  {
    Violated("the reader has no vtkOBuffer output");
  }
  if (*reader->GetLastError())
  {
    if (!IsEmpty(output))
    {
      Violated("a failed read left a non-empty output:", reader->GetLastError());
    }
  }
  else
  {
    CheckGoodRead(output);
  }
  return 0;
}
