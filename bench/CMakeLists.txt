# vmocap_bench: the Google Benchmark binary (speed lives here, never in tests). Every bench/*_bench.cc is
# compiled in (each module adds its own file; re-run cmake after adding one) and every module library that
# exists is linked.
file(GLOB VMOCAP_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cc)
add_executable(vmocap_bench ${VMOCAP_BENCH_SOURCES})
foreach(module core video image body render bvh synth track ik trajectory refine export pipeline eval editor)
  if(TARGET vmocap_${module})
    target_link_libraries(vmocap_bench PRIVATE vmocap_${module})
  endif()
endforeach()
target_link_libraries(vmocap_bench PRIVATE benchmark::benchmark benchmark::benchmark_main)
target_compile_definitions(vmocap_bench PRIVATE
  VMOCAP_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
  VMOCAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
