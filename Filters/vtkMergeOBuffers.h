// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkMergeOBuffers
 * @brief   Premix volumes, meshes, point clouds and depth images into one 3D nonuniform
 *          O-buffer on one base grid (paper §7).
 *
 * One repeatable input port, like vtkAppendPolyData (AddInputConnection / AddInputData,
 * RemoveAllInputs). Each connection is an input; its index is the order of connection.
 * - An input that carries the O-buffer structure (a vtkOBuffer, or a plain vtkPolyData with the
 *   O-buffer arrays, as ParaView delivers it) is adopted. One that carries some of the arrays
 *   but not a consistent structure is an error.
 * - Any other vtkPolyData (a mesh, or a point cloud) is converted on the way with
 *   vtkPolyDataToOBuffer onto the output grid, in ConversionMode, with the output's bits.
 * - An empty input contributes no sample but keeps its source id and name.
 *
 * The output grid (always 3D):
 * - Box: Bounds when set, else the union of the inputs' bounds (decoded sample positions of
 *   O-buffer inputs, all points of plain inputs).
 * - Explicit Spacing (all components > 0): the cells of that size cover the box, the first grid
 *   point half a cell inside its minimum corner (as vtkPolyDataToOBuffer).
 * - Otherwise, when a 3D O-buffer input exists: the grid of the reference input (GridInput,
 *   or by default the 3D O-buffer input with the smallest cell volume, ties: the first) with its
 *   spacing and its origin moved by whole cells so that the grid points cover the box: every
 *   position in the box has its nearest grid point in the grid, and the reference's grid points
 *   (a CT's voxels) stay grid points.
 * - Otherwise (only plain or 2D inputs): Resolution cells along the longest axis of the box.
 * - BitsPerAxis: set, or -1 (default) for the largest of the O-buffer inputs' (float offsets,
 *   0, count as the largest), 8 when no input is an O-buffer.
 *
 * Placement: every input sample goes to its own decoded position on the output grid; offsets
 * are re-quantized, never resampled through the grid. When a 3D input's grid is aligned with
 * the output's (bitwise equal spacing, origins a whole number of cells apart to within 1e-6
 * cells), its sample keeps its grid point (shifted) and its offset in grid units is
 * re-quantized directly: with equal bits the quantized offsets are copied exactly, and a float
 * offset of 0 (a voxel on its grid point) stays 0. Otherwise the decoded world position is
 * located on the output grid (Grid::Locate) and quantized. Either way the decoded output
 * position is within the output's quantization bound, sqrt(3)/2 x 2^-bits cells (per axis
 * 2^-(bits+1) cells), of the input's decoded position. Samples outside an explicit grid are
 * dropped, with a warning that counts them (NumberOfDroppedSamples). The output is not
 * adaptive: a sample of an adaptive input (refinement level L, offsets of bits + L bits, in the
 * point array "OBufferLevels") decodes at its full precision and is re-quantized with the
 * output's bits like any other; the levels are not carried (yet).
 *
 * Overlap rules (CellRule) decide between samples of different inputs that land in one output
 * cell; the samples of one input are never thinned by the merge (an input that is itself
 * nonuniform stays so: its converter decided how many samples a cell needs):
 * - KEEP_ALL (default): every sample, a nonuniform O-buffer.
 * - KEEP_NEAREST: the inputs whose nearest sample (on the output grid, after re-quantization)
 *   is nearest to the grid point keep all their samples of the cell, the others lose theirs.
 *   Exact ties keep every tied input, so the result does not depend on the input order.
 * - KEEP_BY_PRIORITY: the inputs of highest priority keep their samples; among several inputs of
 *   that priority, KEEP_NEAREST decides. An input's priority is the value given with
 *   SetInputPriority(index, value), else its index: later inputs win.
 * With uniform inputs, KEEP_NEAREST and KEEP_BY_PRIORITY store one sample per cell, which is the
 * paper's reduction of redundancy. An input that is itself a merge is one input here.
 *
 * Order: the samples of a cell are in input order, then in the input's own sample order.
 * The output is the same for any number of threads.
 *
 * Source ids: every sample has the point array "SourceId" (vtkIntArray, one component), in
 * 0 .. NumberOfSources-1, and the field data "SourceNames" (vtkStringArray) has one name per
 * source. Input i's sources start at the number of sources of inputs 0..i-1. A plain input or
 * O-buffer is one source; its name is the one given with SetInputName, else the first value of
 * its field array "Name" (a vtkStringArray) when that is not empty, else "Source N" (N its
 * source id). An input that
 * already has a valid SourceId (a merge of a merge: integral, one component, values in
 * 0 .. count-1 where count is the size of its "SourceNames", or max+1 without them) keeps its
 * sources: source s of it becomes first + s, with its name from its "SourceNames". An invalid
 * SourceId is ignored, with a warning, and the input is one source.
 *
 * Attributes: the union, by name, of the inputs' point-data arrays (the O-buffer's own arrays,
 * OBufferLevels included, and SourceId excepted), in the order they first appear. Where the
 * inputs disagree on the type, the values are promoted to a type that holds them all exactly:
 * any floating type gives
 * float, or double when a double or an integral type of 32 bits or more is involved (a CT's int16
 * scalars and a mesh's float scalars give float); integral types only give the smallest
 * integral type that covers them all (int16 and uint16 give int32), double when none does.
 * Arrays whose numbers of components disagree, and arrays that are not numeric, are dropped
 * with a warning. A sample whose input lacks an array gets NaN (floating types) or 0 (integral
 * types) in every component. Field data "SourceHasArray" (vtkUnsignedCharArray, one tuple per
 * source, one component per attribute array, named after it) says which source supplied which
 * array (1) and which got the default (0). Active attributes (scalars, normals, ...) are those of
 * the first input that has one of that type; "Normals" becomes the active normals when no input
 * made any array the active normals. Other field data of the inputs is not carried.
 *
 * Errors (no output): no input, an input that is not a vtkPolyData, an input with a NaN or
 * infinite point (a plain one; an O-buffer's positions are decoded and always finite), broken
 * O-buffer arrays, only empty inputs without an explicit grid, a wrong explicit grid (zero or
 * negative spacing, bounds inverted on one or two axes, more than 2^30 points per axis), an
 * explicit grid that holds none of the samples, a GridInput that is not a 3D O-buffer input,
 * and an input the converter refuses (its error is repeated with the input's index).
 */
#ifndef vtkMergeOBuffers_h
#define vtkMergeOBuffers_h

#include "vtkOBufferAlgorithm.h"
#include "vtkOBufferFiltersModule.h" // for export macro

#include <cstdint> // for std::uint64_t
#include <map>     // for std::map
#include <string>  // for std::string
#include <vector>  // for std::vector

class vtkOBuffer;
class vtkOBufferBuilder;
namespace obuffer
{
struct Grid;
struct MergeInput;
}

class VTKOBUFFERFILTERS_EXPORT vtkMergeOBuffers : public vtkOBufferAlgorithm
{
public:
  static vtkMergeOBuffers* New();
  vtkTypeMacro(vtkMergeOBuffers, vtkOBufferAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// Names of the arrays the merge writes.
  static const char* SourceIdArrayName() { return "SourceId"; }
  static const char* SourceNamesArrayName() { return "SourceNames"; }
  static const char* SourceHasArrayArrayName() { return "SourceHasArray"; }
  /// Field array (vtkStringArray) of an input that names it.
  static const char* InputNameArrayName() { return "Name"; }
  ///@}

  enum CellRules
  {
    KEEP_ALL = 0,
    KEEP_NEAREST = 1,
    KEEP_BY_PRIORITY = 2
  };

  ///@{
  /// What is kept where samples of different inputs share a cell (see the class comment).
  /// Default KEEP_ALL.
  vtkSetClampMacro(CellRule, int, KEEP_ALL, KEEP_BY_PRIORITY);
  vtkGetMacro(CellRule, int);
  void SetCellRuleToKeepAll() { this->SetCellRule(KEEP_ALL); }
  void SetCellRuleToKeepNearest() { this->SetCellRule(KEEP_NEAREST); }
  void SetCellRuleToKeepByPriority() { this->SetCellRule(KEEP_BY_PRIORITY); }
  const char* GetCellRuleAsString();
  ///@}

  ///@{
  /// Priority of input `index` for KEEP_BY_PRIORITY; larger wins. Unset: the index itself.
  void SetInputPriority(int index, double priority);
  double GetInputPriority(int index);
  void RemoveAllInputPriorities();
  ///@}

  ///@{
  /// Name of input `index`'s source in SourceNames, before its field array "Name" (ParaView
  /// sets the pipeline browser's names here). Not used for an input that is a merge: its
  /// sources keep their names. GetInputName returns "" when unset.
  void SetInputName(int index, const char* name);
  const char* GetInputName(int index);
  void RemoveAllInputNames();
  ///@}

  ///@{
  /// Index of the 3D O-buffer input whose grid (spacing, and origin up to whole cells) the
  /// output uses when Spacing is not set. Default -1: the one with the smallest cells.
  vtkSetClampMacro(GridInput, int, -1, VTK_INT_MAX);
  vtkGetMacro(GridInput, int);
  ///@}

  ///@{
  /// Cells along the longest axis of the box when neither Spacing nor an O-buffer input gives
  /// the spacing. Default 256.
  vtkSetClampMacro(Resolution, int, 1, 1 << 30);
  vtkGetMacro(Resolution, int);
  ///@}

  ///@{
  /// Explicit cell size, every component > 0. Default (0, 0, 0): unset. Anything else (a zero,
  /// negative or non-finite component) is an error.
  vtkSetVector3Macro(Spacing, double);
  vtkGetVector3Macro(Spacing, double);
  ///@}

  ///@{
  /// Box the grid covers. Unset (every min > max, the default): the union of the inputs'
  /// bounds. Inverted on one or two axes only is an error.
  vtkSetVector6Macro(Bounds, double);
  vtkGetVector6Macro(Bounds, double);
  ///@}

  ///@{
  /// Bits per axis of the output's offsets: 0 (float offsets), 1..16, or -1 (default): the
  /// largest of the O-buffer inputs' (8 without O-buffer inputs).
  vtkSetClampMacro(BitsPerAxis, int, -1, 16);
  vtkGetMacro(BitsPerAxis, int);
  ///@}

  ///@{
  /// Mode of vtkPolyDataToOBuffer for plain inputs converted on the way (its UNIFORM,
  /// NONUNIFORM, ADAPTIVE). Default uniform, as the converter's.
  vtkSetClampMacro(ConversionMode, int, 0, 2);
  vtkGetMacro(ConversionMode, int);
  void SetConversionModeToUniform() { this->SetConversionMode(0); }
  void SetConversionModeToNonuniform() { this->SetConversionMode(1); }
  void SetConversionModeToAdaptive() { this->SetConversionMode(2); }
  ///@}

  ///@{
  /// Results of the last run: samples (and points of plain inputs) outside an explicit grid,
  /// samples removed by the cell rule, and the number of sources (the size of SourceNames).
  vtkGetMacro(NumberOfDroppedSamples, vtkIdType);
  vtkGetMacro(NumberOfRemovedSamples, vtkIdType);
  vtkGetMacro(NumberOfSources, int);
  ///@}

protected:
  vtkMergeOBuffers();
  ~vtkMergeOBuffers() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  /// Adopt or check every input, and find its bounds.
  bool GatherInputs(vtkInformationVector* inputs, std::vector<obuffer::MergeInput>& records);
  /// The output grid (see the class comment).
  bool ChooseGrid(const std::vector<obuffer::MergeInput>& records, obuffer::Grid& grid);
  /// Convert the plain inputs onto the output grid with vtkPolyDataToOBuffer.
  bool ConvertPlainInputs(std::vector<obuffer::MergeInput>& records, const obuffer::Grid& grid);
  /// Source ids and names of every input.
  void AssignSources(std::vector<obuffer::MergeInput>& records, std::vector<std::string>& names);
  /// Put every sample into the builder (ids in input order); keys and squared distances when
  /// a rule needs them. Returns the number of samples inside the grid.
  vtkIdType PlaceSamples(std::vector<obuffer::MergeInput>& records, const obuffer::Grid& grid,
    vtkOBufferBuilder* builder, std::vector<std::uint64_t>& keys, std::vector<double>& distances);
  /// Delete the samples that lose their cell to another input's.
  void ApplyCellRule(const std::vector<obuffer::MergeInput>& records,
    const std::vector<std::uint64_t>& keys, const std::vector<double>& distances,
    vtkOBufferBuilder* builder);
  /// SourceId and the union of the attributes, into the builder's sample data; fills `has`
  /// (source x attribute array) and the attribute names.
  bool MergeAttributes(const std::vector<obuffer::MergeInput>& records, vtkOBufferBuilder* builder,
    std::vector<std::string>& arrayNames, std::vector<unsigned char>& has);
  /// SourceNames and SourceHasArray.
  void AddSourceFieldData(vtkOBuffer* output, const std::vector<std::string>& names,
    const std::vector<std::string>& arrayNames, const std::vector<unsigned char>& has);

  int CellRule = KEEP_ALL;
  int GridInput = -1;
  int Resolution = 256;
  double Spacing[3] = { 0.0, 0.0, 0.0 };
  double Bounds[6] = { 1.0, -1.0, 1.0, -1.0, 1.0, -1.0 };
  int BitsPerAxis = -1;
  int ConversionMode = 0;
  vtkIdType NumberOfDroppedSamples = 0;
  vtkIdType NumberOfRemovedSamples = 0;
  int NumberOfSources = 0;

private:
  vtkMergeOBuffers(const vtkMergeOBuffers&) = delete;
  void operator=(const vtkMergeOBuffers&) = delete;

  std::map<int, double> InputPriorities;
  std::map<int, std::string> InputNames;
};

#endif
