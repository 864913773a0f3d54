# The lab GUI. Paths are relative to app/gui/.
sp_add_executable(symphoto SOURCES main.cpp DEPS sp_ui)
target_include_directories(symphoto PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/app/include)
