# glassnav-sim: the closed-loop simulator and the benchmark of tab:sim. OpenCV imgproc/imgcodecs only for
# the top-down plot; JSON output with nlohmann_json.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
glassnav_add_tool(glassnav-sim SOURCES main.cpp output.cpp benchmark_output.cpp plot.cpp
                  LINK glassnav::sim CLI11::CLI11 nlohmann_json::nlohmann_json opencv_core opencv_imgproc
                       opencv_imgcodecs)
