# sbw_generate_idl(<target> <idl file>)
# Runs fastddsgen at build time and builds the generated types into a static
# library <target>. The plain data types need only Fast CDR; the PubSubTypes
# (needed by the DDS transport only) go into <target>_pubsub, which links Fast DDS.
find_program(FASTDDSGEN_EXECUTABLE fastddsgen REQUIRED)

function(sbw_generate_idl target idl)
  get_filename_component(stem ${idl} NAME_WE)
  set(out ${CMAKE_BINARY_DIR}/generated/sbw/msg)
  set(types_src ${out}/${stem}.cxx)
  set(types_hdr ${out}/${stem}.h)
  set(pubsub_src ${out}/${stem}PubSubTypes.cxx)
  set(pubsub_hdr ${out}/${stem}PubSubTypes.h)
  add_custom_command(
    OUTPUT ${types_src} ${types_hdr} ${pubsub_src} ${pubsub_hdr}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${out}
    COMMAND ${FASTDDSGEN_EXECUTABLE} -replace -d ${out} ${idl} > ${out}/fastddsgen.log
    DEPENDS ${idl}
    COMMENT "fastddsgen ${stem}.idl"
    VERBATIM)
  add_library(${target} STATIC ${types_src})
  target_include_directories(${target} PUBLIC ${CMAKE_BINARY_DIR}/generated)
  # fixed_string<N> lives in a header-only part of Fast DDS; no Fast DDS library is linked.
  target_link_libraries(${target} PUBLIC fastcdr)
  get_target_property(rtps_inc fastrtps INTERFACE_INCLUDE_DIRECTORIES)
  if(rtps_inc)
    target_include_directories(${target} SYSTEM PUBLIC ${rtps_inc})
  endif()
  target_compile_options(${target} PRIVATE -w)
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)

  add_library(${target}_pubsub STATIC ${pubsub_src})
  target_link_libraries(${target}_pubsub PUBLIC ${target} fastrtps)
  target_compile_options(${target}_pubsub PRIVATE -w)
endfunction()
