# Runs fastddsgen on one IDL file (cmake -P). fastddsgen also writes code for every file the IDL includes;
# only the file's own outputs are kept, in a folder mirroring the IDL's, so each type is compiled once.
get_filename_component(dir ${FILE} DIRECTORY)
get_filename_component(name ${FILE} NAME_WE)
set(tmp ${OUT}/.tmp/${dir}/${name})
file(REMOVE_RECURSE ${tmp})
file(MAKE_DIRECTORY ${tmp} ${OUT}/${dir})
execute_process(COMMAND ${GEN} -typeros2 -replace -I ${ROOT} -d ${tmp} ${ROOT}/${FILE}
                RESULT_VARIABLE rc OUTPUT_VARIABLE log ERROR_VARIABLE log)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "fastddsgen failed on ${FILE}:\n${log}")
endif()
foreach(suffix .h .cxx PubSubTypes.h PubSubTypes.cxx)
  if(NOT EXISTS ${tmp}/${name}${suffix})
    message(FATAL_ERROR "fastddsgen wrote no ${name}${suffix} for ${FILE}:\n${log}")
  endif()
  file(COPY_FILE ${tmp}/${name}${suffix} ${OUT}/${dir}/${name}${suffix} ONLY_IF_DIFFERENT)
endforeach()
file(REMOVE_RECURSE ${tmp})
