# sbw_generate_idl(<target> <idl file> [OUTPUT_DIR <dir under generated/>]
#                  [INCLUDE_DIRS <idl include dirs...>] [LINK <targets...>])
# Runs fastddsgen at build time and builds the generated types into a static
# library <target>. The data types need only Fast CDR; the DDS type support
# is the transport's own generic one (components/dds), so fastddsgen's
# PubSubTypes are generated but not compiled. OUTPUT_DIR defaults to sbw/msg
# (headers included as "sbw/msg/<stem>.h"). An IDL that #includes another
# gets that one generated too; only its own .cxx is compiled here, and the
# included types come from LINK (e.g. sbw_msgs). The IDL text is compiled in
# too, for self-describing recordings (components/runtime/idl_sources.h).
find_program(FASTDDSGEN_EXECUTABLE fastddsgen REQUIRED)

function(sbw_generate_idl target idl)
  cmake_parse_arguments(ARG "" "OUTPUT_DIR" "INCLUDE_DIRS;LINK" ${ARGN})
  if(NOT ARG_OUTPUT_DIR)
    set(ARG_OUTPUT_DIR sbw/msg)
  endif()
  get_filename_component(stem ${idl} NAME_WE)
  set(out ${CMAKE_BINARY_DIR}/generated/${ARG_OUTPUT_DIR})
  set(types_src ${out}/${stem}.cxx)
  set(types_hdr ${out}/${stem}.h)
  set(include_flags)
  foreach(dir ${ARG_INCLUDE_DIRS})
    list(APPEND include_flags -I ${dir})
  endforeach()
  add_custom_command(
    OUTPUT ${types_src} ${types_hdr}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${out}
    COMMAND ${FASTDDSGEN_EXECUTABLE} -replace ${include_flags} -d ${out} ${idl} > ${out}/fastddsgen-${stem}.log
    DEPENDS ${idl}
    COMMENT "fastddsgen ${stem}.idl"
    VERBATIM)
  # The types' code and the IDL text in one object (cmake/EmbedIdl.cmake).
  set(with_idl ${out}/${stem}_with_idl.cc)
  add_custom_command(
    OUTPUT ${with_idl}
    COMMAND ${CMAKE_COMMAND} -DIDL=${idl} -DTYPES_SOURCE=${types_src} -DOUTPUT=${with_idl}
            -P ${CMAKE_SOURCE_DIR}/cmake/EmbedIdl.cmake
    DEPENDS ${idl} ${types_src} ${CMAKE_SOURCE_DIR}/cmake/EmbedIdl.cmake
    COMMENT "embed ${stem}.idl"
    VERBATIM)
  add_library(${target} STATIC ${with_idl})
  target_include_directories(${target} PRIVATE ${CMAKE_SOURCE_DIR}/components)
  target_include_directories(${target} PUBLIC ${CMAKE_BINARY_DIR}/generated ${out})
  # fixed_string<N> lives in a header-only part of Fast DDS; no Fast DDS library is linked.
  target_link_libraries(${target} PUBLIC fastcdr ${ARG_LINK})
  get_target_property(rtps_inc fastrtps INTERFACE_INCLUDE_DIRECTORIES)
  if(rtps_inc)
    target_include_directories(${target} SYSTEM PUBLIC ${rtps_inc})
  endif()
  target_compile_options(${target} PRIVATE -w)
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()
