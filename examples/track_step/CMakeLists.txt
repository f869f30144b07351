# A program outside the Reflex tree that uses the installed package:
#   cmake -S examples/track_step -B build-example -DCMAKE_PREFIX_PATH=<Reflex's install prefix>
cmake_minimum_required(VERSION 3.22)
project(ReflexTrackStep LANGUAGES CXX)
find_package(Reflex 0.1 CONFIG REQUIRED COMPONENTS ik world)
add_executable(track_step main.cc)
target_link_libraries(track_step PRIVATE Reflex::ik Reflex::world)
