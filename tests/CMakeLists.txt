# Every sub-folder with a CMakeLists.txt is one part (a format, a tool, a test group).
nytr_add_subfolders()
