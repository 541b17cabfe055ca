// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file   OBufferImageDisplay.h
 * @brief  Draws a rectangle of a premultiplied float RGBA image over the current viewport,
 *         each image pixel onto exactly the viewport pixel it was rendered for; the last step
 *         of vtkOBufferVolumeMapper's frame.
 *
 * VTK's vtkOpenGLRayCastImageDisplayHelper, which the mapper used before, stretches a texture
 * of n pixels from its first to its last texel centre over n pixels and filters it linearly:
 * every pixel is resampled, shifted by up to half a pixel at the rectangle's edges, and no
 * longer sits where it was depth-tested against the opaque geometry. Here the texture is read
 * with texelFetch at the fragment's own pixel, so what the window shows is the renderer's
 * image, clamped to [0, 1] and rounded to 16 bits, blended "over" (one, one minus source
 * alpha) in front of what is drawn, without writing depth.
 *
 * Plain C++ over VTK's OpenGL objects (vtkTextureObject, vtkOpenGLHelper, the render window's
 * shader cache); not wrapped.
 */
#ifndef OBufferImageDisplay_h
#define OBufferImageDisplay_h

#include "vtkNew.h"

#include <memory>
#include <vector>

class vtkOpenGLHelper;
class vtkRenderer;
class vtkTextureObject;
class vtkWindow;

namespace obuffer
{
class ImageDisplay
{
public:
  ImageDisplay();
  ~ImageDisplay();
  ImageDisplay(const ImageDisplay&) = delete;
  ImageDisplay& operator=(const ImageDisplay&) = delete;

  /// Draws the pixels [rect[0], rect[2]] x [rect[1], rect[3]] (inclusive, rows from the
  /// bottom) of `rgba`, an image of the renderer's viewport size `size`, onto the same pixels
  /// of the renderer's viewport (an empty rectangle, rect[2] < rect[0] or rect[3] < rect[1],
  /// draws nothing). The renderer's window must be an OpenGL one and current. Returns false
  /// (and draws nothing) when the GL objects could not be made.
  bool Draw(vtkRenderer* renderer, const float* rgba, const int size[2], const int rect[4]);

  void ReleaseGraphicsResources(vtkWindow* window);

private:
  std::vector<unsigned short> Pixels; // the rectangle, 16-bit RGBA
  vtkNew<vtkTextureObject> Texture;
  std::unique_ptr<vtkOpenGLHelper> Quad;
};
} // namespace obuffer

#endif
