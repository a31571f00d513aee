# Writes the man page particles.1 with help2man from the built binary: its --help and --version,
# and a SUBCOMMANDS section holding each subcommand's --help verbatim.
#   cmake -DPARTICLES=… -DHELP2MAN=… -DOUTPUT=… -P man_page.cmake
execute_process(COMMAND ${PARTICLES} --bash-completion OUTPUT_VARIABLE completion RESULT_VARIABLE rc)
string(REGEX MATCH "case \\$w in ([a-z|]+)\\)" _ "${completion}")
string(REPLACE "|" ";" subcommands "${CMAKE_MATCH_1}")
if(NOT rc EQUAL 0 OR NOT subcommands)
  message(FATAL_ERROR "${PARTICLES} --bash-completion: no subcommands")
endif()
set(include "[SUBCOMMANDS]\n")
foreach(sub IN LISTS subcommands)
  execute_process(COMMAND ${PARTICLES} ${sub} --help OUTPUT_VARIABLE help RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${PARTICLES} ${sub} --help failed")
  endif()
  # roff: a backslash is \e; a line starting with . or ' would be a request.
  string(REPLACE "\\" "\\e" help "${help}")
  string(REGEX REPLACE "(^|\n)([.'])" "\\1\\\\&\\2" help "${help}")
  string(APPEND include ".SS particles ${sub}\n.nf\n${help}.fi\n")
endforeach()
string(APPEND include "[SEE ALSO]\nThe manual pages of the source tree: README.md and docs/ (run.md, scenes.md, design.md).\n")
file(WRITE ${OUTPUT}.include "${include}")
execute_process(COMMAND ${HELP2MAN} --no-info --no-discard-stderr --section 1
    --name "parallel 2D disk simulations" --include ${OUTPUT}.include --output ${OUTPUT} ${PARTICLES}
  RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "help2man failed on ${PARTICLES}")
endif()
