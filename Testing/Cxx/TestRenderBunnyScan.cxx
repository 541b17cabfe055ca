// SPDX-License-Identifier: BSD-3-Clause
// Baseline image: the Stanford bunny range scan bun000 as a uniform 256^3 O-buffer at 8 bits,
// decoded by vtkOBufferToPolyData and drawn with VTK's own point mapper.
#include "vtkActor.h"
#include "vtkCamera.h"
#include "vtkNew.h"
#include "vtkOBuffer.h"
#include "vtkOBufferToPolyData.h"
#include "vtkPLYReader.h"
#include "vtkPolyDataMapper.h"
#include "vtkPolyDataToOBuffer.h"
#include "vtkProperty.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkTesting.h"

#include <gtest/gtest.h>

#include <string>

TEST(RenderBunnyScan, MatchesBaseline)
{
  vtkNew<vtkPLYReader> reader;
  reader->SetFileName((std::string(OBUFFER_DATA_DIR) + "/bunny_scans/bun000.ply").c_str());
  vtkNew<vtkPolyDataToOBuffer> toOBuffer;
  toOBuffer->SetInputConnection(reader->GetOutputPort());
  toOBuffer->SetResolution(256);
  toOBuffer->SetBitsPerAxis(8);
  toOBuffer->SetModeToUniform();
  vtkNew<vtkOBufferToPolyData> toPoints;
  toPoints->SetInputConnection(toOBuffer->GetOutputPort());
  toPoints->Update();
  ASSERT_GT(toOBuffer->GetOBufferOutput()->GetNumberOfSamples(), 20000);

  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputConnection(toPoints->GetOutputPort());
  mapper->ScalarVisibilityOff();
  vtkNew<vtkActor> actor;
  actor->SetMapper(mapper);
  actor->GetProperty()->SetRepresentationToPoints();
  actor->GetProperty()->SetPointSize(2);
  actor->GetProperty()->SetColor(0.95, 0.85, 0.6);
  vtkNew<vtkRenderer> renderer;
  renderer->AddActor(actor);
  renderer->SetBackground(0.1, 0.1, 0.15);
  renderer->GetActiveCamera()->SetPosition(0, 0, 1);
  renderer->GetActiveCamera()->SetFocalPoint(0, 0, 0);
  renderer->GetActiveCamera()->SetViewUp(0, 1, 0);
  renderer->ResetCamera();
  renderer->GetActiveCamera()->Zoom(1.3);
  vtkNew<vtkRenderWindow> window;
  window->SetSize(400, 400);
  window->SetMultiSamples(0);
  window->AddRenderer(renderer);
  window->Render();

  vtkNew<vtkTesting> testing;
  testing->AddArgument("-V");
  testing->AddArgument(OBUFFER_BASELINE_DIR "/TestRenderBunnyScan.png");
  testing->AddArgument("-T");
  testing->AddArgument(OBUFFER_TEMP_DIR);
  testing->SetRenderWindow(window);
  // VTK 9.1's image-difference metric; 10 is VTK's own default for its baselines.
  EXPECT_EQ(testing->RegressionTest(10.0), vtkTesting::PASSED);
}
