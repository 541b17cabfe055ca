// SPDX-License-Identifier: BSD-3-Clause
// vtkImageDataToOBuffer on real CT volumes (Testing/Data/ct: the uint8 tooth, the uint16 headsq,
// the int16 cranium, the float32 CGAL skull), on synthetic images of every scalar type with odd
// dimensions, non-unit spacing, a non-zero origin and extents that do not start at 0, and on
// depth images (a synthetic two-plane depth image with a camera, and the Stanford bunny range
// scans through vtkRangeGridPLYReader). Every check is against an independent computation:
// voxel counts by iterating the image, positions from the image's own geometry, normals from
// vtkImageGradient, analytic planes, meshes rebuilt here from the documented rule, distances
// from VTK's locators and vtkOBufferErrorMetrics.
#include "OBufferGrid.h"
#include "OBufferTestUtilities.h"
#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkCommand.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkImageDataToOBuffer.h"
#include "vtkImageExtractComponents.h"
#include "vtkImageGradient.h"
#include "vtkIntArray.h"
#include "vtkKdTreePointLocator.h"
#include "vtkMath.h"
#include "vtkMatrix3x3.h"
#include "vtkMatrix4x4.h"
#include "vtkMetaImageReader.h"
#include "vtkNew.h"
#include "vtkOBJReader.h"
#include "vtkOBuffer.h"
#include "vtkOBufferErrorMetrics.h"
#include "vtkPiecewiseFunction.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkRangeGridPLYReader.h"
#include "vtkSMPTools.h"
#include "vtkSmartPointer.h"
#include "vtkStaticCellLocator.h"
#include "vtkGenericCell.h"
#include "vtkTimerLog.h"
#include "vtkUnsignedCharArray.h"
#include "vtkVolume16Reader.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <string>
#include <vector>

namespace
{
const std::string Data = OBUFFER_DATA_DIR;
using Keep = std::function<bool(double)>;

vtkSmartPointer<vtkImageData> ReadVolume(const std::string& name)
{
  vtkNew<vtkMetaImageReader> reader;
  reader->SetFileName((Data + "/ct/" + name).c_str());
  reader->Update();
  vtkSmartPointer<vtkImageData> image = reader->GetOutput();
  EXPECT_GT(image->GetNumberOfPoints(), 0) << name;
  return image;
}

struct Result
{
  vtkSmartPointer<vtkOBuffer> OB;
  int Errors = 0;
  int Warnings = 0;
  std::string LastError; // every error message, in order
  std::string LastWarning;
};

Result Execute(vtkImageDataToOBuffer* filter)
{
  vtkNew<obuffer_test::ErrorObserver> observer;
  observer->Watch(filter);
  observer->Watch(filter->GetExecutive());
  filter->Modified();
  filter->Update();
  Result r;
  r.OB = vtkSmartPointer<vtkOBuffer>::New();
  r.OB->ShallowCopy(filter->GetOutput());
  r.Errors = observer->Errors;
  r.Warnings = observer->Warnings;
  r.LastError = observer->AllErrors;
  r.LastWarning = observer->LastWarning;
  filter->RemoveObservers(vtkCommand::ErrorEvent);
  filter->RemoveObservers(vtkCommand::WarningEvent);
  filter->GetExecutive()->RemoveObservers(vtkCommand::ErrorEvent);
  filter->GetExecutive()->RemoveObservers(vtkCommand::WarningEvent);
  return r;
}

/// The image's gradient by vtkImageGradient (3D, boundaries handled), of one component.
vtkSmartPointer<vtkImageData> Gradient(
  vtkImageData* image, int component, const int* slab = nullptr)
{
  vtkNew<vtkImageExtractComponents> extract;
  extract->SetInputData(image);
  extract->SetComponents(component);
  vtkNew<vtkImageGradient> gradient;
  gradient->SetInputConnection(extract->GetOutputPort());
  gradient->SetDimensionality(3);
  gradient->HandleBoundariesOn();
  if (slab)
  {
    const int* e = image->GetExtent();
    int extent[6] = { e[0], e[1], e[2], e[3], slab[0], slab[1] };
    gradient->UpdateExtent(extent);
  }
  else
  {
    gradient->Update();
  }
  return gradient->GetOutput();
}

struct CheckOptions
{
  int Component = 0;
  int Bits = 8;
  bool OwnGrid = true;
  const int* GradientSlab = nullptr; // compare normals for voxels with k in [slab0, slab1] only
  bool CheckGradient = true;
};

/**
 * The core check of a volume conversion: the sample count equals an independent count of the
 * voxels `keep` accepts, each sample decodes to a distinct kept voxel's position within the
 * quantization bound (2^-(b+1) spacings per axis; float offsets: exact up to 1e-12 relative),
 * carries that voxel's values in every point array, and its normal and gradient magnitude
 * are vtkImageGradient's (normal = -g/|g|) within float rounding.
 */
void CheckVolume(vtkImageData* image, vtkOBuffer* ob, const Keep& keep, const CheckOptions& opt)
{
  const int* e = image->GetExtent();
  const double* o = image->GetOrigin();
  const double* h = image->GetSpacing();
  const vtkIdType nx = e[1] - e[0] + 1, ny = e[3] - e[2] + 1, nz = e[5] - e[4] + 1;
  vtkIdType expected = 0;
  for (int k = e[4]; k <= e[5]; ++k)
  {
    for (int j = e[2]; j <= e[3]; ++j)
    {
      for (int i = e[0]; i <= e[1]; ++i)
      {
        const double v = image->GetScalarComponentAsDouble(i, j, k, opt.Component);
        expected += (std::isfinite(v) && keep(v)) ? 1 : 0;
      }
    }
  }
  ASSERT_EQ(ob->GetNumberOfSamples(), expected);
  if (opt.OwnGrid)
  {
    for (int a = 0; a < 3; ++a)
    {
      EXPECT_EQ(ob->GetOrigin()[a], o[a] + e[2 * a] * h[a]);
      EXPECT_EQ(ob->GetSpacing()[a], h[a]);
      EXPECT_EQ(ob->GetDimensions()[a], e[2 * a + 1] - e[2 * a] + 1);
    }
    EXPECT_EQ(ob->GetBitsPerAxis(), opt.Bits);
  }
  vtkSmartPointer<vtkImageData> gradient;
  if (opt.CheckGradient)
  {
    gradient = Gradient(image, opt.Component, opt.GradientSlab);
  }
  vtkPointData* in = image->GetPointData();
  vtkPointData* out = ob->GetPointData();
  vtkDataArray* normals = out->GetArray("Normals");
  vtkDataArray* magnitude = out->GetArray("GradientMagnitude");
  ASSERT_NE(normals, nullptr);
  ASSERT_NE(magnitude, nullptr);
  EXPECT_EQ(out->GetNormals(), normals);
  EXPECT_EQ(normals->GetNumberOfComponents(), 3);
  EXPECT_EQ(normals->GetDataType(), VTK_FLOAT);
  std::vector<vtkDataArray*> pairs[2];
  for (int a = 0; a < in->GetNumberOfArrays(); ++a)
  {
    vtkDataArray* src = in->GetArray(a);
    vtkDataArray* dst = src && src->GetName() ? out->GetArray(src->GetName()) : nullptr;
    ASSERT_NE(dst, nullptr) << "array " << a << " is not carried";
    EXPECT_EQ(dst->GetDataType(), src->GetDataType());
    EXPECT_EQ(dst->GetNumberOfComponents(), src->GetNumberOfComponents());
    pairs[0].push_back(src);
    pairs[1].push_back(dst);
  }
  const double perAxis = opt.Bits ? obuffer::QuantizationErrorPerAxis(opt.Bits) : 0.0;
  std::vector<unsigned char> seen(static_cast<size_t>(nx * ny * nz), 0);
  double worst = 0.0;
  vtkIdType gradientChecks = 0;
  for (vtkIdType s = 0; s < ob->GetNumberOfSamples(); ++s)
  {
    double x[3];
    ob->GetSamplePosition(s, x);
    int idx[3];
    for (int a = 0; a < 3; ++a)
    {
      idx[a] = static_cast<int>(std::lround((x[a] - o[a]) / h[a]));
      const double voxel = o[a] + idx[a] * h[a];
      const double error = std::fabs(x[a] - voxel);
      const double bound = perAxis * ob->GetSpacing()[a] + 1e-12 * (std::fabs(voxel) + h[a]);
      ASSERT_LE(error, bound) << "sample " << s << " axis " << a;
      worst = std::max(worst, error / ob->GetSpacing()[a]);
      ASSERT_GE(idx[a], e[2 * a]);
      ASSERT_LE(idx[a], e[2 * a + 1]);
    }
    const vtkIdType v = (idx[0] - e[0]) + nx * ((idx[1] - e[2]) + ny * (idx[2] - e[4]));
    ASSERT_EQ(seen[static_cast<size_t>(v)], 0) << "two samples of one voxel";
    seen[static_cast<size_t>(v)] = 1;
    const double value = image->GetScalarComponentAsDouble(idx[0], idx[1], idx[2], opt.Component);
    ASSERT_TRUE(keep(value)) << "sample " << s << " has value " << value;
    for (size_t a = 0; a < pairs[0].size(); ++a)
    {
      for (int c = 0; c < pairs[0][a]->GetNumberOfComponents(); ++c)
      {
        ASSERT_EQ(pairs[1][a]->GetComponent(s, c), pairs[0][a]->GetComponent(v, c))
          << pairs[0][a]->GetName() << " at sample " << s;
      }
    }
    if (!gradient ||
      (opt.GradientSlab && (idx[2] < opt.GradientSlab[0] || idx[2] > opt.GradientSlab[1])))
    {
      continue;
    }
    double g[3];
    for (int c = 0; c < 3; ++c)
    {
      g[c] = gradient->GetScalarComponentAsDouble(idx[0], idx[1], idx[2], c);
    }
    if (!std::isfinite(g[0] + g[1] + g[2]))
    {
      continue; // next to a NaN: vtkImageGradient says NaN, the filter's rule is checked elsewhere
    }
    const double length = vtkMath::Norm(g);
    ASSERT_NEAR(magnitude->GetComponent(s, 0), length, 1e-6 * std::max(1.0, length)) << s;
    for (int c = 0; c < 3; ++c)
    {
      const double n = length > 0 ? -g[c] / length : 0.0;
      ASSERT_NEAR(normals->GetComponent(s, c), n, 2e-6) << "sample " << s << " component " << c;
    }
    ++gradientChecks;
  }
  if (opt.CheckGradient)
  {
    EXPECT_GT(gradientChecks, 0);
  }
  std::cout << "  " << ob->GetNumberOfSamples() << " samples, worst decode error " << worst
            << " cells per axis (bound " << perAxis << "), " << gradientChecks
            << " normals checked\n";
}

vtkSmartPointer<vtkPiecewiseFunction> Ramp(double zeroUpTo, double full, double top)
{
  auto f = vtkSmartPointer<vtkPiecewiseFunction>::New();
  f->AddPoint(zeroUpTo, 0.0);
  f->AddPoint(full, top);
  return f;
}

/// A synthetic 2-component image of the given scalar type: extent [3, 9] x [-2, 2] x [5, 7]
/// (7 x 5 x 3), spacing (0.7, 1.3, 2.1), origin (-4.5, 10.25, 3), values 0..100 that vary
/// along every axis, and an int point array "Label".
vtkSmartPointer<vtkImageData> Synthetic(int type)
{
  auto image = vtkSmartPointer<vtkImageData>::New();
  image->SetExtent(3, 9, -2, 2, 5, 7);
  image->SetSpacing(0.7, 1.3, 2.1);
  image->SetOrigin(-4.5, 10.25, 3.0);
  image->AllocateScalars(type, 2);
  image->GetPointData()->GetScalars()->SetName("Density");
  vtkNew<vtkIntArray> label;
  label->SetName("Label");
  label->SetNumberOfTuples(image->GetNumberOfPoints());
  vtkIdType p = 0;
  for (int k = 5; k <= 7; ++k)
  {
    for (int j = -2; j <= 2; ++j)
    {
      for (int i = 3; i <= 9; ++i, ++p)
      {
        const int v = (i * 37 + (j + 2) * 11 + k * k * 5) % 101;
        image->SetScalarComponentFromDouble(i, j, k, 0, 100 - v);
        image->SetScalarComponentFromDouble(i, j, k, 1, v);
        label->SetValue(p, i - j + 10 * k);
      }
    }
  }
  image->GetPointData()->AddArray(label);
  return image;
}
} // namespace

// The tooth (uint8, 103 x 94 x 161, odd dimensions): the image's own grid, an opacity function.
TEST(ImageDataToOBuffer, ToothWithOpacityFunction)
{
  auto tooth = ReadVolume("tooth_103x94x161_uint8.mhd");
  auto opacity = Ramp(90.0, 160.0, 0.6); // 0 up to 90 (air and soft background)
  for (int bits : { 8, 4, 0 })
  {
    vtkNew<vtkImageDataToOBuffer> filter;
    filter->SetInputData(tooth);
    filter->SetOpacityFunction(opacity);
    filter->SetBitsPerAxis(bits);
    Result r = Execute(filter);
    ASSERT_EQ(r.Errors, 0) << r.LastError;
    CheckOptions opt;
    opt.Bits = bits;
    CheckVolume(tooth, r.OB, [&](double v) { return opacity->GetValue(v) > 0; }, opt);
    EXPECT_EQ(filter->GetNumberOfVoxels(), 103 * 94 * 161);
    EXPECT_EQ(filter->GetNumberOfKeptSamples(), r.OB->GetNumberOfSamples());
    EXPECT_LT(r.OB->GetNumberOfSamples(), filter->GetNumberOfVoxels()); // air was dropped
    EXPECT_GT(r.OB->GetNumberOfSamples(), 0);
  }
}

// headsq (uint16, spacing 3.2 x 3.2 x 1.5) with a scalar range; and the README's note that
// vtkVolume16Reader returns the same slices flipped in y.
TEST(ImageDataToOBuffer, HeadsqWithScalarRange)
{
  auto head = ReadVolume("headsq/headsq.mhd");
  int dims[3];
  head->GetDimensions(dims);
  ASSERT_EQ(dims[0], 64);
  ASSERT_EQ(dims[1], 64);
  ASSERT_EQ(dims[2], 93);
  EXPECT_EQ(head->GetScalarType(), VTK_UNSIGNED_SHORT);
  vtkNew<vtkVolume16Reader> v16;
  v16->SetDataDimensions(64, 64);
  v16->SetImageRange(1, 93);
  v16->SetFilePrefix((Data + "/ct/headsq/quarter").c_str());
  v16->SetDataByteOrderToLittleEndian();
  v16->SetDataSpacing(3.2, 3.2, 1.5);
  v16->Update();
  vtkImageData* flipped = v16->GetOutput();
  for (int k = 0; k < 93; k += 7)
  {
    for (int j = 0; j < 64; ++j)
    {
      for (int i = 0; i < 64; i += 3)
      {
        ASSERT_EQ(head->GetScalarComponentAsDouble(i, j, k, 0),
          flipped->GetScalarComponentAsDouble(i, 63 - j, k, 0));
      }
    }
  }

  vtkNew<vtkImageDataToOBuffer> filter;
  filter->SetInputData(head);
  filter->SetScalarRange(500.0, 4000.0);
  Result r = Execute(filter);
  ASSERT_EQ(r.Errors, 0) << r.LastError;
  CheckVolume(head, r.OB, [](double v) { return v >= 500.0 && v <= 4000.0; }, CheckOptions());
  // The range and an opacity function together keep what both keep.
  auto opacity = Ramp(1000.0, 2000.0, 1.0);
  filter->SetOpacityFunction(opacity);
  r = Execute(filter);
  ASSERT_EQ(r.Errors, 0);
  CheckVolume(head, r.OB,
    [&](double v) { return v >= 500.0 && v <= 4000.0 && opacity->GetValue(v) > 0; },
    CheckOptions());
  // Changing the function re-executes the pipeline (GetMTime follows it).
  const vtkIdType before = r.OB->GetNumberOfSamples();
  opacity->AddPoint(1500.0, 0.0);
  opacity->AddPoint(1999.0, 0.0);
  filter->Update();
  EXPECT_LT(filter->GetOBufferOutput()->GetNumberOfSamples(), before);
}

// The cranium (int16 HU, 256 x 256 x 108): a bone window, the hybrid-rendering use case. Also
// prints the numbers for the report (samples, bytes per sample, time); they are not asserted.
TEST(ImageDataToOBuffer, CraniumBoneWindow)
{
  auto cranium = ReadVolume("cranium_ct0051_256x256x108_int16.mhd");
  EXPECT_EQ(cranium->GetScalarType(), VTK_SHORT);
  auto bone = vtkSmartPointer<vtkPiecewiseFunction>::New();
  bone->AddPoint(-1024.0, 0.0);
  bone->AddPoint(225.0, 0.0); // InVesalius's bone mask starts at 226 HU
  bone->AddPoint(400.0, 0.3);
  bone->AddPoint(1500.0, 0.9);
  bone->AddPoint(3071.0, 1.0);
  vtkNew<vtkImageDataToOBuffer> filter;
  filter->SetInputData(cranium);
  filter->SetOpacityFunction(bone);
  vtkNew<vtkTimerLog> timer;
  timer->StartTimer();
  Result r = Execute(filter);
  timer->StopTimer();
  ASSERT_EQ(r.Errors, 0) << r.LastError;
  const vtkIdType n = r.OB->GetNumberOfSamples();
  const unsigned long kib = r.OB->GetActualMemorySize();
  std::cout << "  cranium bone window: " << n << " of " << filter->GetNumberOfVoxels()
            << " voxels kept, " << kib << " KiB, " << 1024.0 * kib / std::max<vtkIdType>(n, 1)
            << " bytes per sample, " << timer->GetElapsedTime() << " s on "
            << vtkSMPTools::GetEstimatedNumberOfThreads() << " threads ("
            << vtkSMPTools::GetBackend() << ")\n";
  const int slab[2] = { 40, 60 };
  CheckOptions opt;
  opt.GradientSlab = slab;
  CheckVolume(cranium, r.OB, [&](double v) { return bone->GetValue(v) > 0; }, opt);
  // Memory follows content: the samples' own bytes (3 offset, 2 brick index, 2 scalar, 12
  // normal, 4 gradient magnitude) plus at most 5 % and 64 KiB of tables, and less than the
  // volume itself (2 bytes per voxel) although each sample carries 21 bytes more than a voxel.
  EXPECT_LE(1024.0 * kib, 1.05 * 23.0 * n + 65536.0);
  EXPECT_LT(1024.0 * kib, 2.0 * filter->GetNumberOfVoxels());
  // The bone normals point out of the bone: at a sample on the bone's surface, a step along
  // the normal lowers the density. Checked on samples with a clear gradient (> 500 HU/mm).
  vtkDataArray* normals = r.OB->GetPointData()->GetArray("Normals");
  vtkDataArray* magnitude = r.OB->GetPointData()->GetArray("GradientMagnitude");
  int outward = 0, inward = 0;
  const double* o = cranium->GetOrigin();
  const double* h = cranium->GetSpacing();
  const int* e = cranium->GetExtent();
  auto valueAt = [&](const double x[3], double& value) {
    int idx[3];
    for (int a = 0; a < 3; ++a)
    {
      idx[a] = static_cast<int>(std::lround((x[a] - o[a]) / h[a]));
      if (idx[a] < e[2 * a] || idx[a] > e[2 * a + 1])
      {
        return false;
      }
    }
    value = cranium->GetScalarComponentAsDouble(idx[0], idx[1], idx[2], 0);
    return true;
  };
  for (vtkIdType s = 0; s < n; s += 97)
  {
    if (magnitude->GetComponent(s, 0) < 500.0)
    {
      continue;
    }
    double x[3], y[3], here, there;
    r.OB->GetSamplePosition(s, x);
    const double* normal = normals->GetTuple3(s);
    for (int a = 0; a < 3; ++a)
    {
      y[a] = x[a] + 2.0 * normal[a]; // 2 mm along the normal
    }
    if (valueAt(x, here) && valueAt(y, there))
    {
      (there < here ? outward : inward)++;
    }
  }
  EXPECT_GT(outward, 20 * std::max(inward, 1)) << outward << " outward, " << inward << " inward";
}

// The CGAL skull (float32): a scalar range, and NaN / infinite voxels, which are invisible:
// dropped, counted, warned about; their neighbours' gradients treat them as the voxel itself.
TEST(ImageDataToOBuffer, FloatSkullWithNonFiniteValues)
{
  auto skull = ReadVolume("cgal_skull_2.9.mhd");
  ASSERT_EQ(skull->GetScalarType(), VTK_FLOAT);
  vtkNew<vtkImageDataToOBuffer> filter;
  filter->SetInputData(skull);
  filter->SetScalarRange(1.5, 10.0);
  Result r = Execute(filter);
  ASSERT_EQ(r.Errors, 0) << r.LastError;
  EXPECT_EQ(r.Warnings, 0);
  CheckVolume(skull, r.OB, [](double v) { return v >= 1.5 && v <= 10.0; }, CheckOptions());

  vtkNew<vtkImageData> holed;
  holed->DeepCopy(skull);
  float* values = static_cast<float*>(holed->GetScalarPointer());
  const vtkIdType n = holed->GetNumberOfPoints();
  vtkIdType injected = 0;
  for (vtkIdType v = 1234; v < n; v += 997, ++injected)
  {
    values[v] = (injected % 3 == 0) ? std::numeric_limits<float>::infinity()
                                    : std::numeric_limits<float>::quiet_NaN();
  }
  filter->SetInputData(holed);
  filter->SetScalarRange(1, -1); // unset: every finite voxel
  r = Execute(filter);
  ASSERT_EQ(r.Errors, 0) << r.LastError;
  EXPECT_EQ(filter->GetNumberOfNonFiniteValues(), injected);
  EXPECT_GE(r.Warnings, 1);
  EXPECT_NE(r.LastWarning.find("NaN or infinite"), std::string::npos) << r.LastWarning;
  EXPECT_EQ(r.OB->GetNumberOfSamples(), n - injected);
  CheckVolume(holed, r.OB, [](double) { return true; }, CheckOptions());
}

// The boundary and non-finite-neighbour rules, and world units, on analytic fields: a linear
// field's central differences are exact inside, halved on the boundary (vtkImageGradient's
// replication), and a NaN neighbour acts like the boundary.
TEST(ImageDataToOBuffer, GradientOfLinearField)
{
  vtkNew<vtkImageData> image;
  image->SetExtent(-2, 4, 1, 5, 0, 3);
  image->SetSpacing(0.5, 2.0, 1.25);
  image->SetOrigin(1.0, -3.0, 7.0);
  image->AllocateScalars(VTK_DOUBLE, 1);
  const double a[3] = { 3.0, -2.0, 5.0 }; // s = a . x (world coordinates)
  for (int k = 0; k <= 3; ++k)
  {
    for (int j = 1; j <= 5; ++j)
    {
      for (int i = -2; i <= 4; ++i)
      {
        double x[3];
        image->TransformIndexToPhysicalPoint(i, j, k, x);
        image->SetScalarComponentFromDouble(i, j, k, 0, vtkMath::Dot(a, x));
      }
    }
  }
  image->SetScalarComponentFromDouble(1, 3, 1, 0, std::numeric_limits<double>::quiet_NaN());
  vtkNew<vtkImageDataToOBuffer> filter;
  filter->SetInputData(image);
  filter->SetBitsPerAxis(0);
  Result r = Execute(filter);
  ASSERT_EQ(r.Errors, 0) << r.LastError;
  ASSERT_EQ(r.OB->GetNumberOfSamples(), 7 * 5 * 4 - 1);
  vtkDataArray* normals = r.OB->GetPointData()->GetArray("Normals");
  vtkDataArray* magnitude = r.OB->GetPointData()->GetArray("GradientMagnitude");
  const int* e = image->GetExtent();
  for (vtkIdType s = 0; s < r.OB->GetNumberOfSamples(); ++s)
  {
    double x[3];
    r.OB->GetSamplePosition(s, x);
    int idx[3];
    double g[3];
    for (int d = 0; d < 3; ++d)
    {
      idx[d] =
        static_cast<int>(std::lround((x[d] - image->GetOrigin()[d]) / image->GetSpacing()[d]));
    }
    for (int d = 0; d < 3; ++d)
    {
      int nb[2][3] = { { idx[0], idx[1], idx[2] }, { idx[0], idx[1], idx[2] } };
      nb[0][d] -= 1;
      nb[1][d] += 1;
      double factor = 1.0;
      for (auto& q : nb)
      {
        const bool outside = q[d] < e[2 * d] || q[d] > e[2 * d + 1];
        const bool hole = q[0] == 1 && q[1] == 3 && q[2] == 1;
        factor -= (outside || hole) ? 0.5 : 0.0;
      }
      g[d] = factor * a[d];
    }
    const double length = vtkMath::Norm(g);
    ASSERT_NEAR(magnitude->GetComponent(s, 0), length, 1e-5 * length) << s;
    for (int d = 0; d < 3; ++d)
    {
      ASSERT_NEAR(normals->GetComponent(s, d), -g[d] / length, 1e-6) << s;
    }
  }
}

// Every scalar type, two components (ArrayComponent selects), odd dimensions, non-unit
// spacing, a non-zero origin, an extent that does not start at 0, a second point array.
TEST(ImageDataToOBuffer, AllScalarTypesAndGeometry)
{
  const int types[] = { VTK_CHAR, VTK_SIGNED_CHAR, VTK_UNSIGNED_CHAR, VTK_SHORT,
    VTK_UNSIGNED_SHORT, VTK_INT, VTK_UNSIGNED_INT, VTK_LONG, VTK_UNSIGNED_LONG, VTK_LONG_LONG,
    VTK_UNSIGNED_LONG_LONG, VTK_FLOAT, VTK_DOUBLE, VTK_ID_TYPE };
  auto opacity = Ramp(35.0, 80.0, 1.0);
  for (int type : types)
  {
    auto image = Synthetic(type);
    for (int component : { 0, 1 })
    {
      vtkNew<vtkImageDataToOBuffer> filter;
      filter->SetInputData(image);
      filter->SetArrayComponent(component);
      filter->SetScalarRange(20.0, 70.0);
      Result r = Execute(filter);
      ASSERT_EQ(r.Errors, 0) << r.LastError;
      CheckOptions opt;
      opt.Component = component;
      SCOPED_TRACE(std::string(vtkImageScalarTypeNameMacro(type)) + " component " +
        std::to_string(component));
      CheckVolume(image, r.OB, [](double v) { return v >= 20.0 && v <= 70.0; }, opt);
      filter->SetOpacityFunction(opacity);
      r = Execute(filter);
      ASSERT_EQ(r.Errors, 0) << r.LastError;
      CheckVolume(image, r.OB,
        [&](double v) { return v >= 20.0 && v <= 70.0 && opacity->GetValue(v) > 0; }, opt);
      EXPECT_EQ(r.OB->GetPointData()->GetScalars()->GetName(), std::string("Density"));
    }
  }
}

// Another grid: each voxel becomes a sample at its own position (no resampling). Coarser
// (Spacing 2.5 voxels): nonuniform keeps every voxel, several per cell; uniform keeps the kept
// voxel nearest each grid point. Finer (Resolution): nonzero offsets. Bounds equal to the
// voxels' box give back the image's grid; smaller Bounds drop (and count) the voxels outside.
TEST(ImageDataToOBuffer, RequestedGrids)
{
  auto tooth = ReadVolume("tooth_103x94x161_uint8.mhd");
  auto keep = [](double v) { return v >= 120.0; };
  vtkNew<vtkImageDataToOBuffer> filter;
  filter->SetInputData(tooth);
  filter->SetScalarRange(120.0, 255.0);
  filter->SetSpacing(2.5, 2.5, 2.5);
  filter->SetModeToNonuniform();
  Result r = Execute(filter);
  ASSERT_EQ(r.Errors, 0) << r.LastError;
  CheckOptions opt;
  opt.OwnGrid = false;
  CheckVolume(tooth, r.OB, keep, opt);
  EXPECT_EQ(r.OB->GetSpacing()[0], 2.5);
  EXPECT_EQ(r.OB->GetDimensions()[0], static_cast<int>(std::ceil(103 / 2.5)));
  vtkIdType most = 0;
  for (vtkIdType b = 0; b < r.OB->GetNumberOfBricks(); ++b)
  {
    vtkIdType range[2];
    r.OB->GetBrickSampleRange(b, range);
    for (vtkIdType s = range[0]; s < range[1];)
    {
      int ijk[3];
      r.OB->GetSampleGridPoint(s, ijk);
      vtkIdType cell[2];
      ASSERT_TRUE(r.OB->FindCellSamples(ijk, cell));
      most = std::max(most, cell[1] - cell[0]);
      s = cell[1];
    }
  }
  EXPECT_GT(most, 8); // up to 27 voxels share a coarse cell
  EXPECT_LE(most, 27);

  // Uniform: one sample per occupied coarse cell, the kept voxel nearest its grid point.
  filter->SetModeToUniform();
  r = Execute(filter);
  ASSERT_EQ(r.Errors, 0) << r.LastError;
  obuffer::Grid grid;
  r.OB->GetGrid(grid);
  std::map<std::int64_t, std::pair<double, vtkIdType>> nearest; // cell -> (distance^2, voxel)
  const int* e = tooth->GetExtent();
  for (int k = e[4]; k <= e[5]; ++k)
  {
    for (int j = e[2]; j <= e[3]; ++j)
    {
      for (int i = e[0]; i <= e[1]; ++i)
      {
        if (!keep(tooth->GetScalarComponentAsDouble(i, j, k, 0)))
        {
          continue;
        }
        double x[3], offset[3];
        tooth->TransformIndexToPhysicalPoint(i, j, k, x);
        std::int64_t ijk[3];
        ASSERT_TRUE(grid.Locate(x, ijk, offset));
        const std::int64_t key =
          ijk[0] + grid.Dimensions[0] * (ijk[1] + grid.Dimensions[1] * ijk[2]);
        // Nearest as the O-buffer measures it: by the decoded (quantized) offsets.
        double d2 = 0.0;
        for (double& u : offset)
        {
          u = obuffer::DequantizeOffset(obuffer::QuantizeOffset(u, 8), 8);
          d2 += u * u;
        }
        int point[3] = { i, j, k };
        const vtkIdType id = tooth->ComputePointId(point);
        auto it = nearest.find(key);
        if (it == nearest.end() || d2 < it->second.first)
        {
          nearest[key] = { d2, id };
        }
      }
    }
  }
  ASSERT_EQ(r.OB->GetNumberOfSamples(), static_cast<vtkIdType>(nearest.size()));
  const double bound = obuffer::QuantizationErrorPerAxis(8) * 2.5 + 1e-12;
  for (vtkIdType s = 0; s < r.OB->GetNumberOfSamples(); ++s)
  {
    int ijk[3];
    r.OB->GetSampleGridPoint(s, ijk);
    const std::int64_t key = ijk[0] +
      grid.Dimensions[0] * (ijk[1] + grid.Dimensions[1] * static_cast<std::int64_t>(ijk[2]));
    const auto it = nearest.find(key);
    ASSERT_NE(it, nearest.end());
    double x[3], voxel[3];
    r.OB->GetSamplePosition(s, x);
    tooth->GetPoint(it->second.second, voxel);
    for (int a = 0; a < 3; ++a)
    {
      ASSERT_LE(std::fabs(x[a] - voxel[a]), bound) << s;
    }
  }

  // Finer: Resolution 250 cells along the longest axis, z's 161 voxels.
  vtkNew<vtkImageDataToOBuffer> fine;
  fine->SetInputData(tooth);
  fine->SetScalarRange(120.0, 255.0);
  fine->SetResolution(250);
  r = Execute(fine);
  ASSERT_EQ(r.Errors, 0) << r.LastError;
  EXPECT_EQ(r.OB->GetDimensions()[2], 250);
  EXPECT_EQ(r.OB->GetDimensions()[0], static_cast<int>(std::ceil(103.0 / (161.0 / 250.0))));
  CheckVolume(tooth, r.OB, keep, opt);
  vtkIdType nonzero = 0;
  for (vtkIdType s = 0; s < r.OB->GetNumberOfSamples(); s += 11)
  {
    double offset[3];
    r.OB->GetSampleOffset(s, offset);
    nonzero += std::fabs(offset[0]) > 0.01 ? 1 : 0;
  }
  EXPECT_GT(nonzero, 0);

  // Bounds = the voxels' box with the image's spacing: the image's own grid again.
  vtkNew<vtkImageDataToOBuffer> boxed;
  boxed->SetInputData(tooth);
  boxed->SetScalarRange(120.0, 255.0);
  boxed->SetBounds(-0.5, 102.5, -0.5, 93.5, -0.5, 160.5);
  r = Execute(boxed);
  ASSERT_EQ(r.Errors, 0) << r.LastError;
  for (int a = 0; a < 3; ++a)
  {
    EXPECT_EQ(r.OB->GetOrigin()[a], 0.0);
    EXPECT_EQ(r.OB->GetSpacing()[a], 1.0);
  }
  CheckVolume(tooth, r.OB, keep, CheckOptions());

  // Smaller Bounds: the voxels outside are dropped, counted and warned about.
  boxed->SetBounds(-0.5, 50.5, -0.5, 93.5, -0.5, 160.5);
  r = Execute(boxed);
  ASSERT_EQ(r.Errors, 0) << r.LastError;
  EXPECT_GE(r.Warnings, 1);
  vtkIdType inside = 0, outside = 0;
  for (int k = e[4]; k <= e[5]; ++k)
  {
    for (int j = e[2]; j <= e[3]; ++j)
    {
      for (int i = e[0]; i <= e[1]; ++i)
      {
        if (keep(tooth->GetScalarComponentAsDouble(i, j, k, 0)))
        {
          (i <= 50 ? inside : outside)++;
        }
      }
    }
  }
  EXPECT_EQ(r.OB->GetNumberOfSamples(), inside);
  EXPECT_EQ(boxed->GetNumberOfDroppedVoxels(), outside);
}

// A rotated image (direction matrix): refused on its own grid; on a requested grid each voxel
// sits at its physical position and the gradient is rotated into world coordinates.
TEST(ImageDataToOBuffer, DirectionMatrix)
{
  vtkNew<vtkImageData> image;
  image->SetExtent(0, 5, 0, 4, 0, 3);
  image->SetSpacing(1.0, 0.5, 2.0);
  image->SetOrigin(10.0, 20.0, 30.0);
  image->SetDirectionMatrix(0, -1, 0, 1, 0, 0, 0, 0, 1); // 90 degrees about z
  image->AllocateScalars(VTK_FLOAT, 1);
  const double a[3] = { 1.0, 2.0, -0.5 };
  for (vtkIdType p = 0; p < image->GetNumberOfPoints(); ++p)
  {
    double x[3];
    const int i = static_cast<int>(p % 6), j = static_cast<int>((p / 6) % 5),
              k = static_cast<int>(p / 30);
    image->TransformIndexToPhysicalPoint(i, j, k, x);
    image->GetPointData()->GetScalars()->SetComponent(p, 0, vtkMath::Dot(a, x));
  }
  vtkNew<vtkImageDataToOBuffer> filter;
  filter->SetInputData(image);
  Result r = Execute(filter);
  EXPECT_GT(r.Errors, 0);
  EXPECT_NE(r.LastError.find("direction"), std::string::npos) << r.LastError;
  EXPECT_EQ(r.OB->GetNumberOfSamples(), 0);
  filter->SetSpacing(0.25, 0.25, 0.25);
  filter->SetModeToNonuniform();
  r = Execute(filter);
  ASSERT_EQ(r.Errors, 0) << r.LastError;
  ASSERT_EQ(r.OB->GetNumberOfSamples(), 6 * 5 * 4);
  vtkNew<vtkPoints> voxels;
  for (int k = 0; k < 4; ++k)
  {
    for (int j = 0; j < 5; ++j)
    {
      for (int i = 0; i < 6; ++i)
      {
        double x[3];
        image->TransformIndexToPhysicalPoint(i, j, k, x);
        voxels->InsertNextPoint(x);
      }
    }
  }
  vtkNew<vtkPolyData> cloud;
  cloud->SetPoints(voxels);
  vtkNew<vtkKdTreePointLocator> locator;
  locator->SetDataSet(cloud);
  locator->BuildLocator();
  vtkDataArray* normals = r.OB->GetPointData()->GetArray("Normals");
  const double bound = std::sqrt(3.0) * obuffer::QuantizationErrorPerAxis(8) * 0.25 + 1e-12;
  int interior = 0;
  for (vtkIdType s = 0; s < r.OB->GetNumberOfSamples(); ++s)
  {
    double x[3], d2;
    r.OB->GetSamplePosition(s, x);
    const vtkIdType v = locator->FindClosestPointWithinRadius(1.0, x, d2);
    ASSERT_LE(std::sqrt(d2), bound);
    const int i = static_cast<int>(v % 6), j = static_cast<int>((v / 6) % 5),
              k = static_cast<int>(v / 30);
    if (i == 0 || i == 5 || j == 0 || j == 4 || k == 0 || k == 3)
    {
      continue;
    }
    ++interior;
    for (int d = 0; d < 3; ++d)
    {
      ASSERT_NEAR(normals->GetComponent(s, d), -a[d] / vtkMath::Norm(a), 1e-6);
    }
  }
  EXPECT_EQ(interior, 4 * 3 * 2);
}

// The result does not depend on the number of threads.
TEST(ImageDataToOBuffer, ThreadIndependent)
{
  auto head = ReadVolume("headsq/headsq.mhd");
  std::vector<vtkSmartPointer<vtkOBuffer>> results;
  for (int threads : { 1, 2, 0 })
  {
    vtkSMPTools::Initialize(threads);
    vtkNew<vtkImageDataToOBuffer> filter;
    filter->SetInputData(head);
    filter->SetOpacityFunction(Ramp(600.0, 1500.0, 1.0));
    Result r = Execute(filter);
    ASSERT_EQ(r.Errors, 0);
    results.push_back(r.OB);
  }
  vtkSMPTools::Initialize(0);
  for (size_t k = 1; k < results.size(); ++k)
  {
    ASSERT_EQ(results[k]->GetNumberOfSamples(), results[0]->GetNumberOfSamples());
    vtkPointData* a = results[0]->GetPointData();
    vtkPointData* b = results[k]->GetPointData();
    ASSERT_EQ(a->GetNumberOfArrays(), b->GetNumberOfArrays());
    for (int i = 0; i < a->GetNumberOfArrays(); ++i)
    {
      vtkDataArray* x = a->GetArray(i);
      vtkDataArray* y = b->GetArray(x->GetName());
      ASSERT_NE(y, nullptr);
      for (vtkIdType t = 0; t < x->GetNumberOfTuples(); ++t)
      {
        for (int c = 0; c < x->GetNumberOfComponents(); ++c)
        {
          ASSERT_EQ(x->GetComponent(t, c), y->GetComponent(t, c)) << x->GetName();
        }
      }
    }
  }
}

// In a parallel pipeline piece 0 converts the whole input and the other pieces are empty.
TEST(ImageDataToOBuffer, Pieces)
{
  auto head = ReadVolume("headsq/headsq.mhd");
  vtkNew<vtkImageDataToOBuffer> filter;
  filter->SetInputData(head);
  filter->SetScalarRange(500.0, 4000.0);
  vtkNew<obuffer_test::ErrorObserver> observer;
  observer->Watch(filter);
  observer->Watch(filter->GetExecutive());
  filter->UpdatePiece(1, 2, 0);
  EXPECT_EQ(filter->GetOBufferOutput()->GetNumberOfSamples(), 0);
  filter->UpdatePiece(0, 2, 0);
  const vtkIdType all = filter->GetOBufferOutput()->GetNumberOfSamples();
  filter->UpdatePiece(0, 1, 0);
  EXPECT_EQ(filter->GetOBufferOutput()->GetNumberOfSamples(), all);
  EXPECT_GT(all, 0);
  EXPECT_EQ(observer->Errors, 0) << observer->AllErrors;
}

// Progress events: several, increasing, ending at 1.
TEST(ImageDataToOBuffer, Progress)
{
  auto tooth = ReadVolume("tooth_103x94x161_uint8.mhd");
  vtkNew<vtkImageDataToOBuffer> filter;
  filter->SetInputData(tooth);
  filter->SetScalarRange(100, 255);
  vtkNew<obuffer_test::ProgressRecorder> recorder;
  recorder->Watch(filter);
  filter->Update();
  const std::vector<double>& progress = recorder->Values;
  ASSERT_GE(progress.size(), 5u);
  EXPECT_TRUE(std::is_sorted(progress.begin(), progress.end()));
  EXPECT_EQ(progress.back(), 1.0);
}

// Bad input: a clear error and no output, each.
TEST(ImageDataToOBuffer, BadInputIsAClearErrorWithNoOutput)
{
  auto check = [](vtkImageDataToOBuffer* filter, const char* word) {
    Result r = Execute(filter);
    EXPECT_GT(r.Errors, 0) << word;
    EXPECT_EQ(r.OB->GetNumberOfSamples(), 0) << word;
    EXPECT_NE(r.LastError.find(word), std::string::npos)
      << "'" << word << "' not in: " << r.LastError;
  };
  auto good = Synthetic(VTK_SHORT);
  {
    vtkNew<vtkImageDataToOBuffer> filter;
    filter->SetInputData(good);
    Result r = Execute(filter);
    ASSERT_EQ(r.Errors, 0); // the baseline works
    ASSERT_EQ(r.OB->GetNumberOfSamples(), good->GetNumberOfPoints());
  }
  {
    vtkNew<vtkImageData> empty;
    empty->SetExtent(0, -1, 0, -1, 0, -1);
    vtkNew<vtkImageDataToOBuffer> filter;
    filter->SetInputData(empty);
    check(filter, "empty");
  }
  for (double bad : { 0.0, -1.0, std::numeric_limits<double>::quiet_NaN() })
  {
    vtkNew<vtkImageData> image;
    image->DeepCopy(good);
    image->SetSpacing(0.7, bad, 2.1);
    vtkNew<vtkImageDataToOBuffer> filter;
    filter->SetInputData(image);
    check(filter, "spacing");
  }
  {
    vtkNew<vtkImageData> image;
    image->DeepCopy(good);
    image->SetOrigin(0.0, std::numeric_limits<double>::infinity(), 0.0);
    vtkNew<vtkImageDataToOBuffer> filter;
    filter->SetInputData(image);
    check(filter, "origin");
  }
  {
    vtkNew<vtkImageData> image;
    image->SetExtent(0, 3, 0, 3, 0, 3);
    vtkNew<vtkImageDataToOBuffer> filter;
    filter->SetInputData(image);
    check(filter, "no point scalars");
  }
  {
    vtkNew<vtkImageDataToOBuffer> filter;
    filter->SetInputData(good);
    filter->SetArrayComponent(2);
    check(filter, "ArrayComponent");
  }
  {
    vtkNew<vtkImageDataToOBuffer> filter;
    filter->SetInputData(good);
    filter->SetScalarRange(std::numeric_limits<double>::quiet_NaN(), 3.0);
    check(filter, "NaN");
  }
  {
    vtkNew<vtkImageDataToOBuffer> filter;
    filter->SetInputData(good);
    filter->SetModeToAdaptive();
    check(filter, "Adaptive");
  }
  {
    vtkNew<vtkImageDataToOBuffer> filter;
    filter->SetInputData(good);
    filter->SetInputTypeToDepthImage();
    check(filter, "slices");
  }
  {
    vtkNew<vtkImageDataToOBuffer> filter;
    filter->AddInputData(good);
    filter->AddInputData(good);
    check(filter, "Several inputs");
  }
  {
    vtkNew<vtkImageData> image;
    image->SetExtent(0, 3, 0, 3, 0, 3);
    vtkNew<vtkFloatArray> cells;
    cells->SetName("CellValues");
    cells->SetNumberOfTuples(27);
    cells->FillValue(1.0f);
    image->GetCellData()->AddArray(cells);
    vtkNew<vtkImageDataToOBuffer> filter;
    filter->SetInputData(image);
    filter->SetInputArrayToProcess(0, 0, 0, vtkDataObject::FIELD_ASSOCIATION_CELLS, "CellValues");
    check(filter, "cell data");
  }
  {
    vtkNew<vtkImageDataToOBuffer> filter;
    filter->SetInputData(good);
    filter->SetSpacing(1.0, -1.0, 1.0);
    check(filter, "Spacing");
    filter->SetSpacing(0.0, 0.0, 0.0);
    filter->SetBounds(0, 1, 1, 0, 0, 1);
    check(filter, "inverted");
  }
  {
    // Not an error: a selection that keeps nothing gives an empty O-buffer and a warning.
    vtkNew<vtkImageDataToOBuffer> filter;
    filter->SetInputData(good);
    filter->SetScalarRange(1000.0, 2000.0);
    Result r = Execute(filter);
    EXPECT_EQ(r.Errors, 0);
    EXPECT_GE(r.Warnings, 1);
    EXPECT_EQ(r.OB->GetNumberOfSamples(), 0);
  }
}

// ------------------------------------------------------------------------------------------
// Depth images
// ------------------------------------------------------------------------------------------
namespace
{
/// A 64 x 48 depth image: a plane at depth 4 behind a 21 x 16 pixel square at depth 2, seen
/// by a camera with fx = fy = 50, cx = 31.5, cy = 23.5, placed by `pose` (row-major).
vtkSmartPointer<vtkImageData> TwoPlanes()
{
  auto image = vtkSmartPointer<vtkImageData>::New();
  image->SetExtent(0, 63, 0, 47, 0, 0);
  image->AllocateScalars(VTK_FLOAT, 1);
  image->GetPointData()->GetScalars()->SetName("Depth");
  for (int j = 0; j < 48; ++j)
  {
    for (int i = 0; i < 64; ++i)
    {
      const bool front = i >= 20 && i <= 40 && j >= 15 && j <= 30;
      image->SetScalarComponentFromDouble(i, j, 0, 0, front ? 2.0 : 4.0);
    }
  }
  image->SetScalarComponentFromDouble(5, 5, 0, 0, 0.0); // an empty pixel
  image->SetScalarComponentFromDouble(6, 5, 0, 0, std::numeric_limits<double>::quiet_NaN());
  return image;
}

const double Intrinsics[4] = { 50.0, 50.0, 31.5, 23.5 };
// A rotation (about the axis (1, 2, 2)/3 by 40 degrees) and a translation.
void Pose(double m[16])
{
  vtkNew<vtkMatrix4x4> r;
  double axis[3] = { 1.0 / 3, 2.0 / 3, 2.0 / 3 };
  const double angle = vtkMath::RadiansFromDegrees(40.0);
  double q[4] = { std::cos(angle / 2), std::sin(angle / 2) * axis[0], std::sin(angle / 2) * axis[1],
    std::sin(angle / 2) * axis[2] };
  double R[3][3];
  vtkMath::QuaternionToMatrix3x3(q, R);
  const double t[3] = { 0.3, -1.2, 2.5 };
  for (int i = 0; i < 3; ++i)
  {
    for (int j = 0; j < 3; ++j)
    {
      m[4 * i + j] = R[i][j];
    }
    m[4 * i + 3] = t[i];
  }
  m[12] = m[13] = m[14] = 0.0;
  m[15] = 1.0;
}

/// Camera-frame z of a world point.
double CameraZ(const double m[16], const double x[3])
{
  double d[3] = { x[0] - m[3], x[1] - m[7], x[2] - m[11] };
  return m[2] * d[0] + m[6] * d[1] + m[10] * d[2]; // third column of R
}

/// The documented mesh of a point image without a camera, rebuilt here: two triangles per full
/// quad (shorter diagonal), one per three-point quad, none with an edge over k footprints.
struct ScanMesh
{
  vtkSmartPointer<vtkPolyData> Mesh;
  vtkIdType Broken = 0;
  double Hx = 0, Hy = 0;
};

ScanMesh RebuildMesh(vtkImageData* image, double k, vtkPoints* sharedPoints = nullptr,
  vtkCellArray* sharedPolys = nullptr)
{
  ScanMesh out;
  int dims[3];
  image->GetDimensions(dims);
  vtkDataArray* P = image->GetPointData()->GetArray("Points");
  vtkDataArray* valid = image->GetPointData()->GetArray("Valid");
  const int nx = dims[0], ny = dims[1];
  auto ok = [&](int p) { return valid->GetComponent(p, 0) != 0.0; };
  auto dist = [&](int a, int b) {
    double x[3], y[3];
    P->GetTuple(a, x);
    P->GetTuple(b, y);
    return std::sqrt(vtkMath::Distance2BetweenPoints(x, y));
  };
  std::vector<double> hx, hy;
  for (int j = 0; j < ny; ++j)
  {
    for (int i = 0; i < nx; ++i)
    {
      const int p = j * nx + i;
      if (ok(p) && i + 1 < nx && ok(p + 1))
      {
        hx.push_back(dist(p, p + 1));
      }
      if (ok(p) && j + 1 < ny && ok(p + nx))
      {
        hy.push_back(dist(p, p + nx));
      }
    }
  }
  std::sort(hx.begin(), hx.end());
  std::sort(hy.begin(), hy.end());
  out.Hx = hx[hx.size() / 2];
  out.Hy = hy[hy.size() / 2];
  vtkSmartPointer<vtkPoints> points = sharedPoints;
  vtkSmartPointer<vtkCellArray> polys = sharedPolys;
  if (!points)
  {
    points = vtkSmartPointer<vtkPoints>::New();
    points->SetDataTypeToDouble();
    polys = vtkSmartPointer<vtkCellArray>::New();
  }
  std::map<int, vtkIdType> id;
  auto pointId = [&](int p) {
    auto it = id.find(p);
    if (it != id.end())
    {
      return it->second;
    }
    double x[3];
    P->GetTuple(p, x);
    return id[p] = points->InsertNextPoint(x);
  };
  auto tri = [&](int a, int b, int c) {
    for (auto e : { std::make_pair(a, b), std::make_pair(b, c), std::make_pair(c, a) })
    {
      const double du = std::abs(e.first % nx - e.second % nx);
      const double dv = std::abs(e.first / nx - e.second / nx);
      if (dist(e.first, e.second) > k * std::hypot(du * out.Hx, dv * out.Hy))
      {
        ++out.Broken;
        return;
      }
    }
    const vtkIdType ids[3] = { pointId(a), pointId(b), pointId(c) };
    polys->InsertNextCell(3, ids);
  };
  for (int j = 0; j + 1 < ny; ++j)
  {
    for (int i = 0; i + 1 < nx; ++i)
    {
      const int a = j * nx + i, b = a + 1, c = a + nx, d = c + 1;
      const int n = ok(a) + ok(b) + ok(c) + ok(d);
      if (n == 4)
      {
        if (dist(a, d) <= dist(b, c))
        {
          tri(a, b, d);
          tri(a, d, c);
        }
        else
        {
          tri(a, b, c);
          tri(b, d, c);
        }
      }
      else if (n == 3)
      {
        if (!ok(a))
          tri(b, d, c);
        else if (!ok(b))
          tri(a, d, c);
        else if (!ok(c))
          tri(a, b, d);
        else
          tri(a, b, c);
      }
    }
  }
  out.Mesh = vtkSmartPointer<vtkPolyData>::New();
  out.Mesh->SetPoints(points);
  out.Mesh->SetPolys(polys);
  return out;
}

vtkSmartPointer<vtkImageData> ReadScan(const std::string& name, bool pose)
{
  vtkNew<vtkRangeGridPLYReader> reader;
  reader->SetFileName((Data + "/bunny_scans/" + name).c_str());
  if (pose)
  {
    reader->SetConfFileName((Data + "/bunny_scans/bun.conf").c_str());
  }
  reader->Update();
  return reader->GetOutput();
}

/// Largest distance from a sample to the nearest of the given points.
double FarthestSample(vtkOBuffer* ob, vtkPoints* points)
{
  vtkNew<vtkPolyData> cloud;
  cloud->SetPoints(points);
  vtkNew<vtkKdTreePointLocator> locator;
  locator->SetDataSet(cloud);
  locator->BuildLocator();
  double worst = 0.0;
  for (vtkIdType s = 0; s < ob->GetNumberOfSamples(); ++s)
  {
    double x[3], y[3];
    ob->GetSamplePosition(s, x);
    cloud->GetPoint(locator->FindClosestPoint(x), y);
    worst = std::max(worst, std::sqrt(vtkMath::Distance2BetweenPoints(x, y)));
  }
  return worst;
}

/// Median and 90th percentile of the sample -> surface distances to a mesh (exact, locator).
std::pair<double, double> DistanceToSurface(vtkOBuffer* ob, vtkPolyData* mesh)
{
  vtkNew<vtkStaticCellLocator> cells;
  cells->SetDataSet(mesh);
  cells->BuildLocator();
  vtkNew<vtkGenericCell> cell;
  std::vector<double> d;
  for (vtkIdType s = 0; s < ob->GetNumberOfSamples(); s += 3)
  {
    double x[3], closest[3], d2;
    vtkIdType id;
    int sub;
    ob->GetSamplePosition(s, x);
    cells->FindClosestPoint(x, closest, cell, id, sub, d2);
    d.push_back(std::sqrt(d2));
  }
  std::sort(d.begin(), d.end());
  return { d[d.size() / 2], d[d.size() * 9 / 10] };
}

/// Mean and maximum sample -> mesh distance, grid units (vtkOBufferErrorMetrics).
std::pair<double, double> SampleToMesh(vtkOBuffer* ob, vtkPolyData* mesh)
{
  vtkNew<vtkOBufferErrorMetrics> metrics;
  metrics->SetInputData(ob);
  metrics->SetMeshData(mesh);
  metrics->SetMeshSamplesPerCellArea(1.0);
  metrics->Update();
  return { metrics->GetSampleToMeshMean(), metrics->GetSampleToMeshMax() };
}
} // namespace

// A depth image with a camera: samples on the two planes within the quantization bound, none
// in the jump between them (the silhouette), all facing the camera; the camera given by
// setters and by field data gives the same O-buffer.
TEST(ImageDataToOBuffer, DepthImageWithCamera)
{
  auto image = TwoPlanes();
  double pose[16];
  Pose(pose);
  vtkNew<vtkImageDataToOBuffer> filter;
  filter->SetInputData(image);
  filter->SetCameraIntrinsics(Intrinsics[0], Intrinsics[1], Intrinsics[2], Intrinsics[3]);
  filter->SetCameraToWorld(pose);
  filter->SetResolution(128);
  Result r = Execute(filter);
  ASSERT_EQ(r.Errors, 0) << r.LastError;
  ASSERT_GT(r.OB->GetNumberOfSamples(), 1000);
  EXPECT_EQ(filter->GetNumberOfValidPixels(), 64 * 48 - 2);
  const double h = r.OB->GetSpacing()[0];
  const double bound = std::sqrt(3.0) / 2.0 * std::ldexp(1.0, -8) * h + 1e-9;
  vtkDataArray* normals = r.OB->GetPointData()->GetNormals();
  ASSERT_NE(normals, nullptr);
  EXPECT_NE(r.OB->GetPointData()->GetArray("Depth"), nullptr);
  int front = 0, back = 0;
  for (vtkIdType s = 0; s < r.OB->GetNumberOfSamples(); ++s)
  {
    double x[3];
    r.OB->GetSamplePosition(s, x);
    const double z = CameraZ(pose, x);
    const bool onFront = std::fabs(z - 2.0) <= bound, onBack = std::fabs(z - 4.0) <= bound;
    ASSERT_TRUE(onFront || onBack) << "sample " << s << " at camera depth " << z;
    (onFront ? front : back)++;
    const double toCamera[3] = { pose[3] - x[0], pose[7] - x[1], pose[11] - x[2] };
    ASSERT_GT(vtkMath::Dot(normals->GetTuple3(s), toCamera), 0.0) << "faces away at " << s;
  }
  EXPECT_GT(front, 100);
  EXPECT_GT(back, 100);
  EXPECT_GT(filter->GetNumberOfBrokenTriangles(), 0);
  // The mesh: no triangle joins the planes.
  vtkPolyData* mesh = filter->GetDepthMesh();
  ASSERT_EQ(mesh->GetNumberOfPolys(), filter->GetNumberOfTriangles());
  for (vtkIdType t = 0; t < mesh->GetNumberOfCells(); ++t)
  {
    vtkIdType n;
    const vtkIdType* ids;
    mesh->GetCellPoints(t, n, ids);
    const double z0 = CameraZ(pose, mesh->GetPoint(ids[0]));
    for (int c = 1; c < 3; ++c)
    {
      ASSERT_NEAR(CameraZ(pose, mesh->GetPoint(ids[c])), z0, 1e-9) << "triangle " << t;
    }
  }

  // The same camera from the image's field data.
  vtkNew<vtkImageData> withCamera;
  withCamera->DeepCopy(image);
  vtkNew<vtkDoubleArray> k;
  k->SetName("CameraIntrinsics");
  k->SetNumberOfComponents(4);
  k->InsertNextTuple(Intrinsics);
  vtkNew<vtkDoubleArray> m;
  m->SetName("CameraToWorld");
  m->SetNumberOfComponents(16);
  m->InsertNextTuple(pose);
  withCamera->GetFieldData()->AddArray(k);
  withCamera->GetFieldData()->AddArray(m);
  vtkNew<vtkImageDataToOBuffer> fromField;
  fromField->SetInputData(withCamera);
  fromField->SetResolution(128);
  Result f = Execute(fromField);
  ASSERT_EQ(f.Errors, 0) << f.LastError;
  ASSERT_EQ(f.OB->GetNumberOfSamples(), r.OB->GetNumberOfSamples());
  for (vtkIdType s = 0; s < r.OB->GetNumberOfSamples(); s += 17)
  {
    double x[3], y[3];
    r.OB->GetSamplePosition(s, x);
    f.OB->GetSamplePosition(s, y);
    ASSERT_EQ(vtkMath::Distance2BetweenPoints(x, y), 0.0);
  }

  // Without breaking (an enormous DepthDiscontinuity), samples appear in the jump: the check
  // above can fail.
  filter->SetDepthDiscontinuity(1e30);
  r = Execute(filter);
  ASSERT_EQ(r.Errors, 0);
  int between = 0;
  for (vtkIdType s = 0; s < r.OB->GetNumberOfSamples(); ++s)
  {
    double x[3];
    r.OB->GetSamplePosition(s, x);
    const double z = CameraZ(pose, x);
    between += (z > 2.1 && z < 3.9) ? 1 : 0;
  }
  EXPECT_GT(between, 10);
}

// bun000 (identity pose) as a point image: the mesh is the documented one (rebuilt here), the
// samples lie on it within the quantization bound (vtkOBufferErrorMetrics), no sample is far
// from every scan point (no triangle spans a depth jump), and they lie on the zippered
// reconstruction within the scan's own noise.
TEST(ImageDataToOBuffer, BunnyScan)
{
  auto scan = ReadScan("bun000.ply", false);
  const double k = 5.0;
  vtkNew<vtkImageDataToOBuffer> filter;
  filter->SetInputData(scan);
  Result r = Execute(filter);
  ASSERT_EQ(r.Errors, 0) << r.LastError;
  EXPECT_EQ(filter->GetNumberOfValidPixels(), 40256);
  ScanMesh rebuilt = RebuildMesh(scan, k);
  EXPECT_EQ(filter->GetNumberOfTriangles(), rebuilt.Mesh->GetNumberOfPolys());
  EXPECT_EQ(filter->GetNumberOfBrokenTriangles(), rebuilt.Broken);
  EXPECT_GT(rebuilt.Broken, 100);
  EXPECT_EQ(r.OB->GetDimensions()[0], 256); // the default resolution along the longest axis (x)
  const auto errors = SampleToMesh(r.OB, rebuilt.Mesh);
  const double worst = errors.second;
  const double quantization = std::sqrt(3.0) / 2.0 * std::ldexp(1.0, -8);
  // The mesh conversion's accuracy (TestMeshToOBuffer): the quantization bound on average,
  // 0.05 cells at most where the surface bends inside a quantization box.
  EXPECT_LE(errors.first, quantization) << "grid units";
  EXPECT_LE(worst, 0.05) << "grid units";
  std::cout << "  bun000: " << r.OB->GetNumberOfSamples() << " samples, "
            << filter->GetNumberOfTriangles() << " triangles, "
            << filter->GetNumberOfBrokenTriangles() << " broken, sample->mesh mean " << errors.first
            << ", max " << worst << " cells, footprints " << rebuilt.Hx << " x " << rebuilt.Hy
            << " m\n";
  // Silhouettes: every point of a kept triangle is within L/sqrt(3) of a vertex, L its longest
  // edge, at most k footprints of a diagonal.
  const double h = r.OB->GetSpacing()[0];
  const double reach = k * std::hypot(rebuilt.Hx, rebuilt.Hy) / std::sqrt(3.0) + quantization * h;
  vtkNew<vtkPoints> scanPoints;
  vtkDataArray* P = scan->GetPointData()->GetArray("Points");
  for (vtkIdType p = 0; p < P->GetNumberOfTuples(); ++p)
  {
    if (scan->GetPointData()->GetArray("Valid")->GetComponent(p, 0) != 0.0)
    {
      scanPoints->InsertNextPoint(P->GetTuple3(p));
    }
  }
  EXPECT_LE(FarthestSample(r.OB, scanPoints), reach);
  // Without a camera the triangles are wound (i, j), (i+1, j), (i, j+1): for the Stanford scans
  // their normals face the scanner, which looks along -z at bun000.
  vtkDataArray* normals = r.OB->GetPointData()->GetNormals();
  ASSERT_NE(normals, nullptr);
  double meanZ = 0.0;
  for (vtkIdType s = 0; s < r.OB->GetNumberOfSamples(); ++s)
  {
    meanZ += normals->GetComponent(s, 2) / r.OB->GetNumberOfSamples();
  }
  EXPECT_GT(meanZ, 0.5);
  // The reconstruction (Testing/Data/meshes/stanford-bunny.obj, bun_zipper's geometry).
  vtkNew<vtkOBJReader> obj;
  obj->SetFileName((Data + "/meshes/stanford-bunny.obj").c_str());
  obj->Update();
  const auto d = DistanceToSurface(r.OB, obj->GetOutput());
  std::cout << "  bun000 -> reconstruction: median " << d.first << " m, 90% " << d.second << " m\n";
  EXPECT_LT(d.first, 0.25e-3); // the scans' noise against the zippered mesh; a wrong pose
  EXPECT_LT(d.second, 1.0e-3); // is off by millimetres
  // Without breaking, triangles bridge the jumps and samples appear far from every point.
  filter->SetDepthDiscontinuity(1e30);
  Result bridged = Execute(filter);
  ASSERT_EQ(bridged.Errors, 0);
  EXPECT_EQ(filter->GetNumberOfBrokenTriangles(), 0);
  EXPECT_GT(FarthestSample(bridged.OB, scanPoints), 2.0 * reach);
}

// Two scans merged in world coordinates (bun000 and bun045 with their bun.conf poses) into one
// O-buffer: samples on the union of the two scan meshes within the quantization bound, none
// far from every scan point, both on the reconstruction, each tagged with its SourceId.
TEST(ImageDataToOBuffer, TwoBunnyScansMerged)
{
  auto a = ReadScan("bun000.ply", true);
  auto b = ReadScan("bun045.ply", true);
  const double k = 5.0;
  vtkNew<vtkImageDataToOBuffer> filter;
  filter->AddInputData(a);
  filter->AddInputData(b);
  Result r = Execute(filter);
  ASSERT_EQ(r.Errors, 0) << r.LastError;
  EXPECT_EQ(filter->GetNumberOfValidPixels(), 40256 + 40097);
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  vtkNew<vtkCellArray> polys;
  ScanMesh ma = RebuildMesh(a, k, points, polys);
  ScanMesh mb = RebuildMesh(b, k, points, polys);
  EXPECT_EQ(filter->GetNumberOfTriangles(), polys->GetNumberOfCells());
  EXPECT_EQ(filter->GetNumberOfBrokenTriangles(), ma.Broken + mb.Broken);
  vtkNew<vtkPolyData> both;
  both->SetPoints(points);
  both->SetPolys(polys);
  const auto errors = SampleToMesh(r.OB, both);
  EXPECT_LE(errors.first, std::sqrt(3.0) / 2.0 * std::ldexp(1.0, -8));
  EXPECT_LE(errors.second, 0.05);
  const double h = r.OB->GetSpacing()[0];
  const double reach = k * std::hypot(std::max(ma.Hx, mb.Hx), std::max(ma.Hy, mb.Hy)) /
      std::sqrt(3.0) + h;
  EXPECT_LE(FarthestSample(r.OB, points), reach);
  vtkDataArray* source = r.OB->GetPointData()->GetArray("SourceId");
  ASSERT_NE(source, nullptr);
  double range[2];
  source->GetRange(range);
  EXPECT_EQ(range[0], 0.0);
  EXPECT_EQ(range[1], 1.0);
  vtkNew<vtkOBJReader> obj;
  obj->SetFileName((Data + "/meshes/stanford-bunny.obj").c_str());
  obj->Update();
  const auto d = DistanceToSurface(r.OB, obj->GetOutput());
  std::cout << "  bun000 + bun045 -> reconstruction: median " << d.first << " m, 90% "
            << d.second << " m, " << r.OB->GetNumberOfSamples() << " samples\n";
  EXPECT_LT(d.first, 0.25e-3); // the scans' noise against the zippered mesh; a wrong pose
  EXPECT_LT(d.second, 1.0e-3); // is off by millimetres
  // A volume among depth images is refused.
  filter->AddInputData(Synthetic(VTK_FLOAT));
  Result mixed = Execute(filter);
  EXPECT_GT(mixed.Errors, 0);
  EXPECT_EQ(mixed.OB->GetNumberOfSamples(), 0);
}

// Bad depth images: no camera, bad intrinsics, a singular pose, no triangle.
TEST(ImageDataToOBuffer, BadDepthImages)
{
  auto image = TwoPlanes();
  auto check = [](vtkImageDataToOBuffer* filter, const char* word) {
    Result r = Execute(filter);
    EXPECT_GT(r.Errors, 0) << word;
    EXPECT_EQ(r.OB->GetNumberOfSamples(), 0) << word;
    EXPECT_NE(r.LastError.find(word), std::string::npos)
      << "'" << word << "' not in: " << r.LastError;
  };
  {
    vtkNew<vtkImageDataToOBuffer> filter;
    filter->SetInputData(image);
    filter->SetInputTypeToDepthImage();
    check(filter, "without a camera");
  }
  {
    vtkNew<vtkImageData> withCamera;
    withCamera->DeepCopy(image);
    vtkNew<vtkDoubleArray> k;
    k->SetName("CameraIntrinsics");
    k->SetNumberOfComponents(4);
    const double zero[4] = { 0.0, 50.0, 31.5, 23.5 };
    k->InsertNextTuple(zero);
    withCamera->GetFieldData()->AddArray(k);
    vtkNew<vtkImageDataToOBuffer> filter;
    filter->SetInputData(withCamera);
    check(filter, "fx and fy");
    vtkNew<vtkDoubleArray> three;
    three->SetName("CameraIntrinsics");
    three->SetNumberOfComponents(3);
    three->InsertNextTuple3(50, 50, 31.5);
    withCamera->GetFieldData()->AddArray(three);
    check(filter, "fx, fy, cx, cy");
  }
  {
    vtkNew<vtkImageDataToOBuffer> filter;
    filter->SetInputData(image);
    filter->SetCameraIntrinsics(50, 50, 31.5, 23.5);
    double singular[16] = { 1, 0, 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 0, 0, 0, 1 };
    filter->SetCameraToWorld(singular);
    check(filter, "not invertible");
    singular[10] = std::numeric_limits<double>::quiet_NaN();
    filter->SetCameraToWorld(singular);
    check(filter, "not finite");
  }
  {
    vtkNew<vtkImageData> empty;
    empty->DeepCopy(image);
    empty->GetPointData()->GetScalars()->Fill(-1.0);
    vtkNew<vtkImageDataToOBuffer> filter;
    filter->SetInputData(empty);
    filter->SetCameraIntrinsics(50, 50, 31.5, 23.5);
    check(filter, "no triangle");
  }
}
