# File formats: dense transports (.npy), hierarchical tensors (HDF5), images (OpenEXR, PNG).
sp_add_library(sp_core_io
  SOURCES
    atomic_file.cpp
    npy.cpp
    tensor_file.cpp
    image_file.cpp
    capture_journal.cpp
  DEPS sp_core_engine hdf5::hdf5 ZLIB::ZLIB OpenEXR::OpenEXR PNG::PNG)
