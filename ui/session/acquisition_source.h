#pragma once

// The ui layer names core's source types as its own: what to measure (SourceSpec, SourceKind),
// its one builder (AcquisitionSource, core/source/acquisition_source.h) and how its ray image
// divides into views (ViewLayout).

#include "core/source/acquisition_source.h"
#include "core/source/view_layout.h"

namespace sp::ui {

using core::AcquisitionSource;
using core::SourceError;
using core::SourceKind;
using core::SourceSpec;
using core::ViewLayout;

}  // namespace sp::ui
