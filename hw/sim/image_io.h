#pragma once
/// Reading floor-plan images (PNG / PGM) as 8-bit grey, with the header
/// checked before decoding (missing file, directory, not an image, more than
/// 16384 pixels a side: an InputError in our words). OpenCV's type in the
/// interface: include this only where OpenCV is used anyway.

#include <opencv2/core.hpp>

#include <string>

namespace trolleybot::hw::sim {

cv::Mat readGreyImage(const std::string& path);

}  // namespace trolleybot::hw::sim
