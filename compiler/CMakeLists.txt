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

add_library(sds_driver STATIC driver/driver.cpp)
target_link_libraries(sds_driver PUBLIC sds_parse sds_sema)
