# glassnav-render: render a TUM-layout RGB-D sequence with glass masks and truth.json from a scene file.
find_package(OpenCV REQUIRED COMPONENTS core)
glassnav_add_tool(glassnav-render SOURCES main.cpp LINK glassnav::sim glassnav::io CLI11::CLI11)
