# The salon: the browser page and its Connect gateway, built with Node 20
# from the packages `npm ci` put in node_modules (scripts/setup runs it).
# Output: build/web/gateway.js, build/web/www/, build/web/gateway-bench.js and
# build/web/upload-check.js.
option(HAIRSIM_WEB "Build the salon page and gateway, and run the web tests" ON)
if(NOT HAIRSIM_WEB)
  return()
endif()
find_program(HAIRSIM_NODE node)
if(NOT HAIRSIM_NODE OR NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/node_modules/.bin/esbuild)
  message(FATAL_ERROR "hairsim: the salon needs node and client/web/node_modules: run "
                      "scripts/setup, or configure with -DHAIRSIM_WEB=OFF")
endif()
file(GLOB_RECURSE web_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.ts
     ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.ts ${CMAKE_CURRENT_SOURCE_DIR}/test/*.ts
     ${CMAKE_CURRENT_SOURCE_DIR}/www/*)
set(web_out ${CMAKE_BINARY_DIR}/web)
add_custom_command(
  OUTPUT ${web_out}/gateway.js ${web_out}/www/app.js
  COMMAND ${HAIRSIM_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/build.mjs ${web_out}
  DEPENDS ${web_sources} ${CMAKE_CURRENT_SOURCE_DIR}/build.mjs
          ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json ${CMAKE_SOURCE_DIR}/proto/hairsim/v1/hairsim.proto
  COMMENT "Building the salon page and gateway (client/web)"
  VERBATIM)
add_custom_target(web ALL DEPENDS ${web_out}/gateway.js ${web_out}/www/app.js)
set(HAIRSIM_GATEWAY ${web_out}/gateway.js PARENT_SCOPE)
set(HAIRSIM_WEB_OUT ${web_out} PARENT_SCOPE)
