# The Dear ImGui + GLFW editor (autorvo-gui) lands here with its issue; nothing to build yet.
