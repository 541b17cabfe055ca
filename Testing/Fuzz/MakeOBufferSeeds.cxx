// SPDX-License-Identifier: BSD-3-Clause
/**
 * MakeOBufferSeeds <directory>: write the fuzzer's seed corpus, small valid .obuf files made
 * with vtkOBufferWriter: 2D and 3D, bits 0/4/8/12/16, uniform and nonuniform, with and without
 * attributes, CompressionLevel 0 and 6, and empty O-buffers; each file twice, as written
 * (<name>.obuf) and with the harness's fixup flag set (<name>.fixup.obuf, see
 * FuzzOBufferReader.cxx). Nothing here is committed: the corpus is made at build/test time.
 *
 * MakeOBufferSeeds --apply-fixup <in> <out>: write what the fuzzer's reader saw for input <in>
 * (the CRCs recomputed when it carries the fixup flag), so that a crasher found in fixup mode
 * can be committed to Testing/Data/Corrupt/ as the file the reader must refuse.
 *
 * MakeOBufferSeeds --read <file>...: what the reader makes of each file as the fuzzer gives it
 * (fixup applied): "refused: <reason>" or "accepted: <samples> samples", for triage.
 */
#include "OBufferFileEditing.h"
#include "OBufferFileTestData.h"

#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>

namespace
{
bool Save(const std::string& path, const std::string& bytes)
{
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  file.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  file.close();
  return static_cast<bool>(file);
}

bool SaveBoth(const std::string& directory, const std::string& name, const std::string& bytes)
{
  std::string fixup = bytes;
  obuffer_test::PutU32At(fixup, obuffer_test::header::Flags, obuffer_test::FuzzFixupFlag);
  return Save(directory + "/" + name + ".obuf", bytes) &&
    Save(directory + "/" + name + ".fixup.obuf", fixup);
}
} // namespace

int main(int argc, char* argv[])
{
  if (argc == 4 && std::strcmp(argv[1], "--apply-fixup") == 0)
  {
    std::ifstream in(argv[2], std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const bool fixed = obuffer_test::ApplyFuzzFixup(bytes);
    if (!in.eof() && in.fail())
    {
      std::fprintf(stderr, "cannot read %s\n", argv[2]);
      return 1;
    }
    std::printf("%s: %s\n", argv[2], fixed ? "fixup applied" : "plain input, copied");
    return Save(argv[3], bytes) ? 0 : 1;
  }
  if (argc >= 3 && std::strcmp(argv[1], "--read") == 0)
  {
    for (int i = 2; i < argc; ++i)
    {
      std::ifstream in(argv[i], std::ios::binary);
      std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      const bool fixed = obuffer_test::ApplyFuzzFixup(bytes);
      vtkObject::GlobalWarningDisplayOff();
      const obuffer_test::ReadResult read = obuffer_test::ReadFromString(bytes);
      if (read.LastError.empty())
      {
        std::printf("%s%s: accepted: %lld samples\n", argv[i], fixed ? " (fixup)" : "",
          static_cast<long long>(read.Output->GetNumberOfSamples()));
      }
      else
      {
        std::printf(
          "%s%s: refused: %s\n", argv[i], fixed ? " (fixup)" : "", read.LastError.c_str());
      }
    }
    return 0;
  }
  if (argc != 2)
  {
    std::fprintf(stderr, "usage: %s <directory> | --apply-fixup <in> <out>\n", argv[0]);
    return 2;
  }
  const std::string directory = argv[1];
  int written = 0;
  for (int dimension : { 2, 3 })
  {
    for (int bits : { 0, 4, 8, 12, 16 })
    {
      for (int attributes = 0; attributes < 2; ++attributes)
      {
        for (int nonuniform = 0; nonuniform < 2; ++nonuniform)
        {
          obuffer_test::Spec spec;
          spec.Dimension = dimension;
          spec.Bits = bits;
          spec.Attributes = attributes != 0;
          spec.Nonuniform = nonuniform != 0;
          spec.Samples = 24;
          spec.Seed =
            static_cast<unsigned>(100 * dimension + 10 * bits + 2 * attributes + nonuniform);
          vtkSmartPointer<vtkOBuffer> ob = obuffer_test::MakeOBuffer(spec);
          for (int level : { 0, 6 })
          {
            std::string error;
            const std::string bytes = ob ? obuffer_test::WriteToString(ob, level, &error) : "";
            const std::string name = std::to_string(dimension) + "d_bits" + std::to_string(bits) +
              (attributes ? "_attr" : "") + (nonuniform ? "_nonuniform" : "_uniform") + "_z" +
              std::to_string(level);
            if (bytes.empty() || !SaveBoth(directory, name, bytes))
            {
              std::fprintf(stderr, "cannot make seed %s: %s\n", name.c_str(), error.c_str());
              return 1;
            }
            ++written;
          }
        }
      }
    }
    for (int bits : { 0, 8 })
    {
      vtkSmartPointer<vtkOBuffer> empty = obuffer_test::MakeEmptyOBuffer(dimension, bits);
      const std::string bytes = empty ? obuffer_test::WriteToString(empty, 0) : "";
      const std::string name =
        std::to_string(dimension) + "d_bits" + std::to_string(bits) + "_empty";
      if (bytes.empty() || !SaveBoth(directory, name, bytes))
      {
        std::fprintf(stderr, "cannot make seed %s\n", name.c_str());
        return 1;
      }
      ++written;
    }
  }
  std::printf("wrote %d seeds (twice each: plain and fixup) to %s\n", written, directory.c_str());
  return 0;
}
