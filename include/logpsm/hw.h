#pragma once
// The hardware model of logpsm (logpsm::hw): the fixed-point rasterizer, its counters, trace,
// depth compressor, memory, timing and cost models, and their configuration. Link logpsm::hw.
#include "logpsm/hw/counters.h"
#include "logpsm/hw/depth_compression.h"
#include "logpsm/hw/depth_plane.h"
#include "logpsm/hw/exp_unit.h"
#include "logpsm/hw/hw_config.h"
#include "logpsm/hw/map_report.h"
#include "logpsm/hw/memory_model.h"
#include "logpsm/hw/page_table.h"
#include "logpsm/hw/raster.h"
#include "logpsm/hw/timing.h"
#include "logpsm/hw/trace.h"
