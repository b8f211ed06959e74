// The image the firmware is built with: the configuration and tables generated
// from firmware/config/ (sixdof-configgen, sixdof-gaingen, sixdof-kin fit-mpr).
#pragma once

#include "firmware/app.hpp"
#include "firmware/generated/firmware_config.hpp"
#include "firmware/generated/gain_table.hpp"
#include "firmware/generated/mpr_table.hpp"

namespace sixdof {

inline AppImage default_image() {
  AppImage image;
  image.config = generated::default_firmware_config();
  image.gain_table = generated::kGainTableBlob;
  image.gain_table_bytes = sizeof generated::kGainTableBlob;
  image.mpr = generated::kMprTable;
  return image;
}

}  // namespace sixdof
