// SPDX-License-Identifier: BSD-3-Clause
#include "OBufferImageDisplay.h"

#include "vtkOpenGLHelper.h"
#include "vtkOpenGLRenderUtilities.h"
#include "vtkOpenGLRenderWindow.h"
#include "vtkOpenGLShaderCache.h"
#include "vtkOpenGLState.h"
#include "vtkOpenGLVertexArrayObject.h"
#include "vtkRenderer.h"
#include "vtkSMPTools.h"
#include "vtkShaderProgram.h"
#include "vtkTextureObject.h"
#include "vtk_glew.h"

#include <algorithm>
#include <cstdint>

namespace obuffer
{
namespace
{
// The pass-through shader of VTK's display helper (vtkTextureObjectVS) is not installed with
// VTK, hence this one, with the attribute names vtkOpenGLRenderUtilities::RenderQuad binds.
const char* const VertexShader = "//VTK::System::Dec\n"
                                 "in vec4 vertexMC;\n"
                                 "in vec2 tcoordMC;\n"
                                 "out vec2 tcoordVC;\n"
                                 "void main()\n"
                                 "{\n"
                                 "  tcoordVC = tcoordMC;\n"
                                 "  gl_Position = vertexMC;\n"
                                 "}\n";

// tcoordVC is (k + 0.5) / n at the centre of the rectangle's k-th pixel column, so the floor
// of tcoordVC x n is k however the interpolation rounds: the texel of that very pixel.
const char* const FragmentShader =
  "//VTK::System::Dec\n"
  "//VTK::Output::Dec\n"
  "in vec2 tcoordVC;\n"
  "uniform sampler2D source;\n"
  "void main()\n"
  "{\n"
  "  ivec2 size = textureSize(source, 0);\n"
  "  ivec2 texel = clamp(ivec2(tcoordVC * vec2(size)), ivec2(0), size - 1);\n"
  "  gl_FragData[0] = texelFetch(source, texel, 0);\n"
  "}\n";
}

ImageDisplay::ImageDisplay() = default;

ImageDisplay::~ImageDisplay() = default;

bool ImageDisplay::Draw(
  vtkRenderer* renderer, const float* rgba, const int size[2], const int rect[4])
{
  auto* window = vtkOpenGLRenderWindow::SafeDownCast(renderer->GetRenderWindow());
  if (!window)
  {
    return false;
  }
  const int used[2] = { rect[2] - rect[0] + 1, rect[3] - rect[1] + 1 };
  if (used[0] <= 0 || used[1] <= 0)
  {
    return true; // nothing to draw
  }
  vtkOpenGLState* state = window->GetState();

  // The rectangle as 16-bit RGBA, clamped to [0, 1]: a float texture of the image's rows in
  // place (GL_UNPACK_ROW_LENGTH) took Mesa's llvmpipe 2 ms more a frame to upload and draw
  // than this conversion and its upload (case 1 of BenchmarkHybridRendering), and 16 bits
  // round the image once more, far below the window's 8.
  this->Pixels.resize(static_cast<size_t>(4) * used[0] * used[1]);
  vtkSMPTools::For(0, used[1], [&](vtkIdType begin, vtkIdType end) {
    for (vtkIdType y = begin; y < end; ++y)
    {
      const float* from =
        rgba + 4 * ((rect[1] + y) * static_cast<std::int64_t>(size[0]) + rect[0]);
      unsigned short* to = this->Pixels.data() + 4 * y * static_cast<std::int64_t>(used[0]);
      for (int i = 0; i < 4 * used[0]; ++i)
      {
        to[i] =
          static_cast<unsigned short>(std::max(0.0f, std::min(1.0f, from[i])) * 65535.0f + 0.5f);
      }
    }
  });
  this->Texture->SetContext(window);
  this->Texture->SetMinificationFilter(vtkTextureObject::Nearest);
  this->Texture->SetMagnificationFilter(vtkTextureObject::Nearest);
  this->Texture->SetWrapS(vtkTextureObject::ClampToEdge);
  this->Texture->SetWrapT(vtkTextureObject::ClampToEdge);
  if (!this->Texture->Create2DFromRaw(
        used[0], used[1], 4, VTK_UNSIGNED_SHORT, this->Pixels.data()))
  {
    return false;
  }

  if (!this->Quad)
  {
    this->Quad.reset(new vtkOpenGLHelper);
  }
  vtkShaderProgram* program = this->Quad->Program
    ? window->GetShaderCache()->ReadyShaderProgram(this->Quad->Program)
    : window->GetShaderCache()->ReadyShaderProgram(VertexShader, FragmentShader, "");
  if (!program)
  {
    return false;
  }
  if (program != this->Quad->Program)
  {
    this->Quad->Program = program;
    this->Quad->VAO->ShaderProgramChanged();
  }

  // The rectangle's corners in the viewport's normalized device coordinates, at the near end
  // of the depth range (the depth test was done per sample against the depth buffer).
  const float x0 = 2.0f * rect[0] / size[0] - 1.0f, x1 = 2.0f * (rect[2] + 1) / size[0] - 1.0f;
  const float y0 = 2.0f * rect[1] / size[1] - 1.0f, y1 = 2.0f * (rect[3] + 1) / size[1] - 1.0f;
  const float depth = -0.998f;
  float vertices[12] = { x0, y0, depth, x1, y0, depth, x1, y1, depth, x0, y1, depth };
  float coordinates[8] = { 0.0f, 0.0f, 1.0f, 0.0f, 1.0f, 1.0f, 0.0f, 1.0f };

  vtkOpenGLState::ScopedglDepthMask depthMask(state);
  vtkOpenGLState::ScopedglEnableDisable blend(state, GL_BLEND);
  vtkOpenGLState::ScopedglBlendFuncSeparate blendFunction(state);
  state->vtkglDepthMask(GL_FALSE);
  state->vtkglEnable(GL_BLEND);
  state->vtkglBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA); // premultiplied "over"
  this->Texture->Activate();
  program->SetUniformi("source", this->Texture->GetTextureUnit());
  vtkOpenGLRenderUtilities::RenderQuad(vertices, coordinates, program, this->Quad->VAO);
  this->Texture->Deactivate();
  return true;
}

void ImageDisplay::ReleaseGraphicsResources(vtkWindow* window)
{
  this->Texture->ReleaseGraphicsResources(window);
  if (this->Quad)
  {
    this->Quad->ReleaseGraphicsResources(window);
    this->Quad.reset();
  }
}
} // namespace obuffer
