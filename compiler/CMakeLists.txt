# The compiler, one target per stage. Dependencies point one way:
# support <- ast <- parse/sema <- driver. ANTLR is private to sds_parse.

add_library(sds_support STATIC support/source.cpp support/diagnostics.cpp support/stack.cpp)
target_include_directories(sds_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sds_support PRIVATE nlohmann_json::nlohmann_json PUBLIC pthread)

add_library(sds_ast STATIC ast/ast_print.cpp)
target_link_libraries(sds_ast PUBLIC sds_support)

add_library(sds_model STATIC model/model.cpp)
target_link_libraries(sds_model PUBLIC sds_support)

# The parser is generated at build time into the build tree, never committed.
set(SDS_GRAMMAR ${PROJECT_SOURCE_DIR}/grammar/Genome.g4)
set(SDS_GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(SDS_GEN_SOURCES
  ${SDS_GEN_DIR}/GenomeLexer.cpp ${SDS_GEN_DIR}/GenomeParser.cpp
  ${SDS_GEN_DIR}/GenomeVisitor.cpp ${SDS_GEN_DIR}/GenomeBaseVisitor.cpp)
add_custom_command(
  OUTPUT ${SDS_GEN_SOURCES}
  COMMAND ${ANTLR4_TOOL} -Dlanguage=Cpp -visitor -no-listener -Xexact-output-dir -o ${SDS_GEN_DIR} ${SDS_GRAMMAR}
  DEPENDS ${SDS_GRAMMAR}
  COMMENT "Generating the genome parser with ANTLR")

add_library(sds_parse STATIC parse/parse.cpp ${SDS_GEN_SOURCES})
target_include_directories(sds_parse PRIVATE ${SDS_GEN_DIR} ${ANTLR4_INCLUDE_DIR})
target_link_libraries(sds_parse PUBLIC sds_ast PRIVATE antlr4_shared)
target_compile_options(sds_parse PRIVATE -Wno-attributes)  # ANTLR headers redeclare with attributes
# Generated code is not ours to warn about.
# The 4.7.2 tool writes u8"" literals, which C++20 makes char8_t.
set_source_files_properties(${SDS_GEN_SOURCES} PROPERTIES COMPILE_OPTIONS "-w;-fno-char8_t")

add_library(sds_sema STATIC sema/imports.cpp sema/sema.cpp)
target_link_libraries(sds_sema PUBLIC sds_ast sds_model)

# The kernel ABI is a C header of the runtime's, shared by kernels and runtime.
add_library(sds_abi INTERFACE)
target_include_directories(sds_abi INTERFACE ${PROJECT_SOURCE_DIR}/runtime)

add_library(sds_ir STATIC ir/ir.cpp)
target_link_libraries(sds_ir PUBLIC sds_support)

add_library(sds_lower STATIC lower/lower.cpp)
target_link_libraries(sds_lower PUBLIC sds_ir sds_model)

add_library(sds_interp STATIC interp/interp.cpp)
target_link_libraries(sds_interp PUBLIC sds_ir sds_abi)

# LLVM is private to codegen + jit: two translation units, one target.
find_package(LLVM 19.1 REQUIRED CONFIG)
add_library(sds_jit STATIC codegen/codegen.cpp jit/jit.cpp)
target_include_directories(sds_jit SYSTEM PRIVATE ${LLVM_INCLUDE_DIRS})
separate_arguments(SDS_LLVM_DEFS NATIVE_COMMAND "${LLVM_DEFINITIONS}")
target_compile_definitions(sds_jit PRIVATE ${SDS_LLVM_DEFS})
target_link_libraries(sds_jit PUBLIC sds_ir sds_abi PRIVATE LLVM ${CMAKE_DL_LIBS})

add_library(sds_driver STATIC driver/driver.cpp driver/cell_table.cpp driver/kernel_bench.cpp driver/doc.cpp)
target_link_libraries(sds_driver PUBLIC sds_parse sds_sema sds_lower sds_interp sds_jit)
