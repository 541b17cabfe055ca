// SPDX-License-Identifier: BSD-3-Clause
// Small helpers shared by the C++ tests.
#ifndef OBufferTestUtilities_h
#define OBufferTestUtilities_h

#include "vtkCommand.h"
#include "vtkExecutive.h"
#include "vtkObject.h"
#include "vtkSmartPointer.h"

#include <string>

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
} // namespace obuffer_test

#endif
