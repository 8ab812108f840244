// 8-bit gray images for matching: conversion from the video's BGR frames.
#pragma once

#include <opencv2/core.hpp>

namespace vmocap {

// Writes the 8-bit luma of `frame` (BGR 8-bit, 3 channels, or already gray 8-bit) into `gray`
// (CV_8UC1, same size, continuous). Reuses `gray`'s buffer when it has the right size.
void ToGray8(const cv::Mat& frame, cv::Mat* gray);

}  // namespace vmocap
