// SPDX-License-Identifier: BSD-3-Clause
// Small helpers shared by the C++ tests.
#ifndef OBufferTestUtilities_h
#define OBufferTestUtilities_h

#include "vtkCommand.h"
#include "vtkDataArray.h"
#include "vtkExecutive.h"
#include "vtkFieldData.h"
#include "vtkOBuffer.h"
#include "vtkObject.h"
#include "vtkPointData.h"
#include "vtkPointSet.h"
#include "vtkSmartPointer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace obuffer_test
{
/// Records the error and warning events of the objects it observes, and keeps them off the
/// terminal: bad-input tests provoke errors on purpose and check that they happened.
class ErrorObserver : public vtkCommand
{
public:
  static ErrorObserver* New() { return new ErrorObserver; }
  void Execute(vtkObject*, unsigned long event, void* data) override
  {
    const std::string text = data ? static_cast<const char*>(data) : "";
    if (event == vtkCommand::ErrorEvent)
    {
      ++this->Errors;
      this->LastError = text;
      this->AllErrors += text + "\n";
    }
    else
    {
      ++this->Warnings;
      this->LastWarning = text;
    }
  }
  void Watch(vtkObject* object)
  {
    object->AddObserver(vtkCommand::ErrorEvent, this);
    object->AddObserver(vtkCommand::WarningEvent, this);
  }
  void Clear()
  {
    this->Errors = this->Warnings = 0;
    this->LastError.clear();
    this->AllErrors.clear();
    this->LastWarning.clear();
  }
  int Errors = 0;
  int Warnings = 0;
  std::string LastError;
  std::string AllErrors;
  std::string LastWarning;
};

/// Records the values of the progress events of the objects it observes, in order.
class ProgressRecorder : public vtkCommand
{
public:
  static ProgressRecorder* New() { return new ProgressRecorder; }
  void Execute(vtkObject*, unsigned long, void* data) override
  {
    this->Values.push_back(*static_cast<const double*>(data));
  }
  void Watch(vtkObject* object) { object->AddObserver(vtkCommand::ProgressEvent, this); }
  std::vector<double> Values;
};

/// Bit-exact equality of two O-buffers (NaN equals NaN): grid, every point array, the brick
/// table; for the tests that compare runs on one and on two threads.
inline void ExpectIdentical(vtkOBuffer* a, vtkOBuffer* b)
{
  ASSERT_EQ(a->GetNumberOfSamples(), b->GetNumberOfSamples());
  for (int k = 0; k < 3; ++k)
  {
    EXPECT_EQ(a->GetOrigin()[k], b->GetOrigin()[k]);
    EXPECT_EQ(a->GetSpacing()[k], b->GetSpacing()[k]);
    EXPECT_EQ(a->GetDimensions()[k], b->GetDimensions()[k]);
  }
  auto same = [](vtkDataArray* x, vtkDataArray* y, const std::string& name)
  {
    ASSERT_NE(x, nullptr) << name;
    ASSERT_NE(y, nullptr) << name;
    ASSERT_EQ(x->GetDataType(), y->GetDataType()) << name;
    ASSERT_EQ(x->GetNumberOfValues(), y->GetNumberOfValues()) << name;
    const int nc = x->GetNumberOfComponents();
    for (vtkIdType v = 0; v < x->GetNumberOfValues(); ++v)
    {
      const double p = x->GetComponent(v / nc, v % nc);
      const double q = y->GetComponent(v / nc, v % nc);
      ASSERT_TRUE(p == q || (std::isnan(p) && std::isnan(q))) << name << " value " << v;
    }
  };
  ASSERT_EQ(a->GetPointData()->GetNumberOfArrays(), b->GetPointData()->GetNumberOfArrays());
  for (int i = 0; i < a->GetPointData()->GetNumberOfArrays(); ++i)
  {
    vtkDataArray* x = a->GetPointData()->GetArray(i);
    same(x, b->GetPointData()->GetArray(x->GetName()), x->GetName());
  }
  for (const char* name : { vtkOBuffer::BrickKeysArrayName(), vtkOBuffer::BrickStartsArrayName() })
  {
    same(a->GetFieldData()->GetArray(name), b->GetFieldData()->GetArray(name), name);
  }
}

/// Every `stride`-th point of `points` is exactly its O-buffer sample's decoded position
/// (vtkOBuffer::GetSamplePosition), for the tests of what a filter outputs as points.
inline void ExpectPointsAtSamples(vtkOBuffer* ob, vtkPointSet* points, vtkIdType stride = 1)
{
  ASSERT_EQ(points->GetNumberOfPoints(), ob->GetNumberOfSamples());
  for (vtkIdType i = 0; i < ob->GetNumberOfSamples(); i += stride)
  {
    double a[3], b[3];
    ob->GetSamplePosition(i, a);
    points->GetPoint(i, b);
    ASSERT_EQ(a[0], b[0]) << "sample " << i;
    ASSERT_EQ(a[1], b[1]) << "sample " << i;
    ASSERT_EQ(a[2], b[2]) << "sample " << i;
  }
}

} // namespace obuffer_test

#endif
