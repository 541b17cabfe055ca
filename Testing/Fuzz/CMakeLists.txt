# The .obuf reader against corrupt, truncated and hostile files.
#   TestOBufferFiles   GoogleTest, any compiler: bit-exact round trips, every corrupt-file case
#                      made from valid files, and every file in Testing/Data/Corrupt/.
#   MakeOBufferSeeds   writes the fuzzer's seed corpus (small valid files; nothing committed).
#   FuzzOBufferReader  libFuzzer target, built with clang and OBUFFER_BUILD_FUZZERS=ON only:
#     CC=clang-14 CXX=clang++-14 cmake -G Ninja -S . -B build-fuzz -DOBUFFER_BUILD_FUZZERS=ON
#     ninja -C build-fuzz FuzzOBufferReader MakeOBufferSeeds && ctest --test-dir build-fuzz -L fuzz
#   That build instruments the OBuffer libraries for coverage with ASan and UBSan, so every
#   program it links runs under the sanitizers (and its Python modules do not load into a
#   plain python3): use it for fuzzing and the C++ tests only.
# The fuzzer and the seed maker need the data model and the IO only; the test converts real
# point clouds too.
set(obuffer_files_libraries
  OBuffer::DataModel OBuffer::IO
  VTK::CommonCore VTK::CommonDataModel VTK::CommonExecutionModel VTK::zlib)
set(obuffer_files_test_libraries
  ${obuffer_files_libraries} OBuffer::Filters VTK::FiltersSources VTK::IOPLY)

option(OBUFFER_BUILD_FUZZERS "Build the libFuzzer target of the .obuf reader (clang only)" OFF)
set(obuffer_fuzzing OFF)
if (OBUFFER_BUILD_FUZZERS)
  if (CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    set(obuffer_fuzzing ON)
  else ()
    message(WARNING "OBUFFER_BUILD_FUZZERS needs clang (CXX=clang++-14); "
      "${CMAKE_CXX_COMPILER_ID} cannot build FuzzOBufferReader, so it is skipped.")
  endif ()
endif ()

if (obuffer_fuzzing)
  # Coverage feedback needs the code under test instrumented, not only the harness: the three
  # libraries get -fsanitize=fuzzer-no-link with ASan and UBSan, and everything that links them
  # links the sanitizer runtimes (ASan's runtime has the coverage callbacks a non-fuzzer needs).
  set(obuffer_sanitize -fsanitize=address,undefined -fno-sanitize-recover=undefined)
  foreach (module IN ITEMS OBuffer::DataModel OBuffer::Filters OBuffer::IO)
    get_target_property(target "${module}" ALIASED_TARGET)
    if (NOT target)
      set(target "${module}")
    endif ()
    target_compile_options("${target}" PRIVATE
      -fsanitize=fuzzer-no-link ${obuffer_sanitize} -fno-omit-frame-pointer -g)
    target_link_options("${target}" PUBLIC ${obuffer_sanitize})
  endforeach ()
endif ()

obuffer_add_gtest(TestOBufferFiles
  SOURCES TestOBufferFiles.cxx
  LIBRARIES ${obuffer_files_test_libraries})
target_compile_definitions(TestOBufferFiles PRIVATE
  "OBUFFER_CORRUPT_DIR=\"${OBUFFER_DATA_DIR}/Corrupt\"")

add_executable(MakeOBufferSeeds MakeOBufferSeeds.cxx)
target_link_libraries(MakeOBufferSeeds PRIVATE ${obuffer_files_libraries})

if (obuffer_fuzzing)
  add_executable(FuzzOBufferReader FuzzOBufferReader.cxx)
  target_compile_options(FuzzOBufferReader PRIVATE
    -fsanitize=fuzzer ${obuffer_sanitize} -fno-omit-frame-pointer -g)
  target_link_options(FuzzOBufferReader PRIVATE -fsanitize=fuzzer ${obuffer_sanitize})
  target_link_libraries(FuzzOBufferReader PRIVATE ${obuffer_files_libraries})

  # ctest -L fuzz: make the seeds, then fuzz for a minute from them and the known crashers.
  set(fuzz_dir "${OBUFFER_TEMP_DIR}/FuzzOBufferReader")
  add_test(NAME FuzzOBufferReader.Seeds
    COMMAND ${CMAKE_COMMAND} -E make_directory "${fuzz_dir}/seeds" "${fuzz_dir}/corpus"
            "${fuzz_dir}/artifacts")
  add_test(NAME FuzzOBufferReader.MakeSeeds COMMAND MakeOBufferSeeds "${fuzz_dir}/seeds")
  add_test(NAME FuzzOBufferReader.Run
    COMMAND FuzzOBufferReader -max_total_time=60 -max_len=65536 -rss_limit_mb=2048 -timeout=30
            -print_final_stats=1 "-artifact_prefix=${fuzz_dir}/artifacts/"
            "-dict=${CMAKE_CURRENT_SOURCE_DIR}/obuf.dict"
            "${fuzz_dir}/corpus" "${fuzz_dir}/seeds" "${OBUFFER_DATA_DIR}/Corrupt")
  set_tests_properties(FuzzOBufferReader.Seeds PROPERTIES
    LABELS fuzz FIXTURES_SETUP obuffer_fuzz_dirs)
  set_tests_properties(FuzzOBufferReader.MakeSeeds PROPERTIES
    LABELS fuzz FIXTURES_REQUIRED obuffer_fuzz_dirs FIXTURES_SETUP obuffer_fuzz_seeds)
  set_tests_properties(FuzzOBufferReader.Run PROPERTIES
    LABELS fuzz FIXTURES_REQUIRED "obuffer_fuzz_dirs;obuffer_fuzz_seeds" TIMEOUT 300)
endif ()
