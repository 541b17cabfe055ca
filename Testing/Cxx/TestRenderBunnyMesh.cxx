// SPDX-License-Identifier: BSD-3-Clause
// Baseline image: the Stanford bunny mesh as a uniform 192^3 O-buffer at 8 bits (one sample on
// the surface per cell it crosses, with normals from the triangles), decoded by
// vtkOBufferToPolyData and drawn lit with VTK's own point mapper.
#include "vtkActor.h"
#include "vtkCamera.h"
#include "vtkNew.h"
#include "vtkOBuffer.h"
#include "vtkOBufferToPolyData.h"
#include "vtkPointData.h"
#include "vtkOBJReader.h"
#include "vtkPolyDataMapper.h"
#include "vtkPolyDataToOBuffer.h"
#include "vtkProperty.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkTesting.h"

#include <gtest/gtest.h>

#include <string>

TEST(RenderBunnyMesh, MatchesBaseline)
{
  vtkNew<vtkOBJReader> reader;
  reader->SetFileName((std::string(OBUFFER_DATA_DIR) + "/meshes/stanford-bunny.obj").c_str());
  vtkNew<vtkPolyDataToOBuffer> toOBuffer;
  toOBuffer->SetInputConnection(reader->GetOutputPort());
  toOBuffer->SetResolution(192);
  toOBuffer->SetBitsPerAxis(8);
  toOBuffer->SetModeToUniform();
  vtkNew<vtkOBufferToPolyData> toPoints;
  toPoints->SetInputConnection(toOBuffer->GetOutputPort());
  toPoints->Update();
  ASSERT_GT(toOBuffer->GetOBufferOutput()->GetNumberOfSamples(), 50000);
  ASSERT_NE(toPoints->GetOutput()->GetPointData()->GetNormals(), nullptr);

  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputConnection(toPoints->GetOutputPort());
  mapper->ScalarVisibilityOff();
  vtkNew<vtkActor> actor;
  actor->SetMapper(mapper);
  actor->GetProperty()->SetRepresentationToPoints();
  actor->GetProperty()->SetPointSize(3);
  actor->GetProperty()->SetColor(0.95, 0.85, 0.6);
  vtkNew<vtkRenderer> renderer;
  renderer->AddActor(actor);
  renderer->SetBackground(0.1, 0.1, 0.15);
  renderer->GetActiveCamera()->SetPosition(-0.3, 0.2, 1);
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
  testing->AddArgument(OBUFFER_BASELINE_DIR "/TestRenderBunnyMesh.png");
  testing->AddArgument("-T");
  testing->AddArgument(OBUFFER_TEMP_DIR);
  testing->SetRenderWindow(window);
  // VTK 9.1's image-difference metric; 10 is VTK's own default for its baselines.
  EXPECT_EQ(testing->RegressionTest(10.0), vtkTesting::PASSED);
}
