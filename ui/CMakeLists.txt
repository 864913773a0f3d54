sp_add_library(sp_ui
  SOURCES
    plots/curve_plot.cpp
  DEPS sp_core_io Qt6::Widgets Qt6::Charts)
