// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkOBufferPositionArray
 * @brief   The points of a vtkOBuffer: xyz decoded on demand from grid point and offset.
 *
 * An O-buffer stores no positions, only each sample's brick, its 12-bit index inside the brick
 * and its quantized offset (see OBufferGrid.h). This array makes the samples look like ordinary
 * vtkPoints to every VTK algorithm and to ParaView: reads decode in double precision, exactly
 * as vtkOBuffer::GetSamplePosition does, and the array costs no memory of its own.
 *
 * Code that needs a raw pointer (GetVoidPointer) or writes (SetTuple, InsertNextTuple, resizing)
 * turns the array into a plain double AOS buffer first, once ("materializes" it), so that VTK
 * code written for vtkDoubleArray keeps working, at the memory cost that code asks for.
 * O-buffer-aware code never needs that: it iterates the encoded arrays of vtkOBuffer.
 *
 * Reads are thread-safe (vtkSMPTools algorithms call them concurrently). Not wrapped: the
 * array is a vtkDataArray to Python, which is all Python needs.
 */
#ifndef vtkOBufferPositionArray_h
#define vtkOBufferPositionArray_h

#include "OBufferGrid.h"
#include "vtkGenericDataArray.h"
#include "vtkOBufferDataModelModule.h" // for export macro
#include "vtkSmartPointer.h"

#include <atomic>
#include <mutex>
#include <vector>

class vtkIdTypeArray;
class vtkTypeInt64Array;
class vtkUnsignedCharArray;
class vtkUnsignedShortArray;

class VTKOBUFFERDATAMODEL_EXPORT vtkOBufferPositionArray
  : public vtkGenericDataArray<vtkOBufferPositionArray, double>
{
  using GenericBase = vtkGenericDataArray<vtkOBufferPositionArray, double>;

public:
  vtkTypeMacro(vtkOBufferPositionArray, GenericBase);
  static vtkOBufferPositionArray* New();
  void PrintSelf(ostream& os, vtkIndent indent) override;

  /**
   * Decode from these arrays (shared, not copied; the caller keeps them unchanged).
   * `offsets` has Dimension components: vtkUnsignedCharArray (1..8 bits),
   * vtkUnsignedShortArray (9..16 bits) or vtkFloatArray (0 bits).
   */
  void SetEncoding(const obuffer::Grid& grid, vtkDataArray* offsets, vtkUnsignedShortArray* local,
    vtkTypeInt64Array* brickKeys, vtkIdTypeArray* brickStarts,
    vtkUnsignedCharArray* levels = nullptr);

  /// True while positions are decoded on demand (nothing materialized).
  bool IsDecoding() const { return !this->Materialized.load(std::memory_order_acquire); }

  /// Position of a sample, decoded (the hot path behind every read).
  void DecodeTuple(vtkIdType tupleIdx, double x[3]) const;
  /// The same for a sample whose brick is known (no search for it).
  void DecodeInBrick(vtkIdType brick, vtkIdType tupleIdx, double x[3]) const;

  ///@{
  /// Every position, three values per tuple, into `out` (GetNumberOfTuples() * 3 values),
  /// decoded brick by brick in parallel (no search for each tuple's brick).
  void DecodeAll(double* out) const;
  void DecodeAll(float* out) const;
  ///@}

  ///@{
  /// vtkGenericDataArray's concept.
  ValueType GetValue(vtkIdType valueIdx) const
  {
    return this->GetTypedComponent(valueIdx / 3, static_cast<int>(valueIdx % 3));
  }
  void SetValue(vtkIdType valueIdx, ValueType value)
  {
    this->SetTypedComponent(valueIdx / 3, static_cast<int>(valueIdx % 3), value);
  }
  void GetTypedTuple(vtkIdType tupleIdx, ValueType* tuple) const
  {
    if (this->IsDecoding())
    {
      this->DecodeTuple(tupleIdx, tuple);
      return;
    }
    const double* p = this->Buffer.data() + 3 * tupleIdx;
    tuple[0] = p[0];
    tuple[1] = p[1];
    tuple[2] = p[2];
  }
  void SetTypedTuple(vtkIdType tupleIdx, const ValueType* tuple);
  ValueType GetTypedComponent(vtkIdType tupleIdx, int comp) const
  {
    if (this->IsDecoding())
    {
      double x[3];
      this->DecodeTuple(tupleIdx, x);
      return x[comp];
    }
    return this->Buffer[3 * tupleIdx + comp];
  }
  void SetTypedComponent(vtkIdType tupleIdx, int comp, ValueType value);
  ///@}

  ///@{
  /// One decode per tuple instead of one per component.
  using GenericBase::GetTuple;
  void GetTuple(vtkIdType tupleIdx, double* tuple) override
  {
    this->GetTypedTuple(tupleIdx, tuple);
  }
  ///@}

  /// Materializes the positions as a double AOS buffer and returns a pointer into it.
  void* GetVoidPointer(vtkIdType valueIdx) override;

  /// Squeezing a decoding array has nothing to reclaim; it must not materialize.
  void Squeeze() override;
  void Initialize() override;
  using GenericBase::DeepCopy;
  void DeepCopy(vtkDataArray* other) override;

  /// Kibibytes owned: zero while decoding (the encoded arrays belong to the O-buffer).
  unsigned long GetActualMemorySize() const override;

protected:
  vtkOBufferPositionArray();
  ~vtkOBufferPositionArray() override;

  ///@{
  /// The bounds of the samples (what vtkPoints::ComputeBounds asks for), decoded brick by
  /// brick in parallel: the generic path decodes each tuple once per component, through a
  /// virtual call and a search for its brick each time. Positions are always finite.
  bool ComputeScalarRange(double* ranges) override;
  bool ComputeFiniteScalarRange(double* ranges) override;
  ///@}

  bool AllocateTuples(vtkIdType numTuples);
  bool ReallocateTuples(vtkIdType numTuples);
  void Materialize();

  obuffer::Grid Grid;
  vtkSmartPointer<vtkDataArray> Offsets;
  vtkSmartPointer<vtkUnsignedShortArray> Local;
  vtkSmartPointer<vtkTypeInt64Array> BrickKeys;
  vtkSmartPointer<vtkIdTypeArray> BrickStarts;
  vtkSmartPointer<vtkUnsignedCharArray> Levels;
  // Raw views of the arrays above, for the decode hot path.
  const unsigned char* Offsets8 = nullptr;
  const unsigned short* Offsets16 = nullptr;
  const float* OffsetsFloat = nullptr;
  const unsigned short* LocalData = nullptr;
  const vtkTypeInt64* BrickKeyData = nullptr;
  const vtkIdType* BrickStartData = nullptr;
  const unsigned char* LevelData = nullptr;
  vtkIdType NumberOfBricks = 0;

  std::vector<double> Buffer;
  std::atomic<bool> Materialized{ true };
  std::mutex MaterializeMutex;

private:
  friend class vtkGenericDataArray<vtkOBufferPositionArray, double>;
  vtkOBufferPositionArray(const vtkOBufferPositionArray&) = delete;
  void operator=(const vtkOBufferPositionArray&) = delete;
};

#endif
