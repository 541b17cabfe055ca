// SPDX-License-Identifier: BSD-3-Clause
// A point cloud (PLY) to a .obuf file:  PointCloudToOBuffer in.ply out.obuf [resolution] [bits]
#include "vtkNew.h"
#include "vtkOBuffer.h"
#include "vtkOBufferReader.h"
#include "vtkOBufferWriter.h"
#include "vtkPLYReader.h"
#include "vtkPolyDataToOBuffer.h"

#include <cstdlib>
#include <iostream>

int main(int argc, char* argv[])
{
  if (argc < 3)
  {
    std::cerr << "usage: " << argv[0] << " in.ply out.obuf [resolution=512] [bits=8]\n";
    return 2;
  }
  vtkNew<vtkPLYReader> reader;
  reader->SetFileName(argv[1]);
  vtkNew<vtkPolyDataToOBuffer> convert;
  convert->SetInputConnection(reader->GetOutputPort());
  convert->SetResolution(argc > 3 ? std::atoi(argv[3]) : 512);
  convert->SetBitsPerAxis(argc > 4 ? std::atoi(argv[4]) : 8);
  convert->SetModeToNonuniform();
  vtkNew<vtkOBufferWriter> writer;
  writer->SetInputConnection(convert->GetOutputPort());
  writer->SetFileName(argv[2]);
  if (writer->Write() != 1 || writer->GetErrorCode() != 0)
  {
    return 1;
  }
  // Read it back and report what the file holds.
  vtkNew<vtkOBufferReader> check;
  check->SetFileName(argv[2]);
  check->Update();
  vtkOBuffer* ob = check->GetOutput();
  if (ob->GetNumberOfSamples() != convert->GetOBufferOutput()->GetNumberOfSamples())
  {
    std::cerr << "the file does not hold what was written\n";
    return 1;
  }
  const int* dims = ob->GetDimensions();
  std::cout << ob->GetNumberOfSamples() << " samples on a " << dims[0] << " x " << dims[1]
            << " x " << dims[2] << " grid, " << ob->GetBitsPerAxis() << " bits per axis\n";
  return 0;
}
