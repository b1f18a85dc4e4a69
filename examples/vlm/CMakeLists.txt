# The VLM adapter: an OpenAI-compatible chat-completions client (libcurl, nlohmann-json), a VLM
# Scorer and Proposer for codex's cross-entropy search, and MuJoCo renders of candidate poses.
find_package(CURL QUIET)
if(NOT CURL_FOUND OR NOT TARGET codex::mujoco)
  message(STATUS "codex: VLM adapter skipped (needs libcurl4-openssl-dev and the MuJoCo example)")
  return()
endif()
add_library(codex_vlm INTERFACE)
target_include_directories(codex_vlm INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(codex_vlm INTERFACE codex::mujoco CURL::libcurl)
target_compile_definitions(codex_vlm INTERFACE CODEX_VLM_PROMPTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/prompts")
add_library(codex::vlm ALIAS codex_vlm)
# codex-demo --scorer vlm
target_link_libraries(codex-demo PRIVATE codex::vlm)
target_compile_definitions(codex-demo PRIVATE CODEX_DEMO_HAS_VLM)

if(CODEX_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_executable(vlm_test ${PROJECT_SOURCE_DIR}/tests/vlm/vlm_test.cpp)
  target_link_libraries(vlm_test PRIVATE codex::vlm codex_project_warnings GTest::gtest_main)
  # Label vlm, not unit: the sanitized tree runs only its loopback cases (scripts/sanitizers.sh).
  gtest_discover_tests(vlm_test PROPERTIES LABELS vlm DISCOVERY_TIMEOUT 60)
endif()
