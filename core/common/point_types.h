#pragma once
/// The point and cloud types every module shares (issue 15, item 4). They live in common, below
/// io, so that geometry and spectral work on clouds without depending on scan files.
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

namespace rasor {

/// One Kinect point: x, y, z in metres (sensor frame), colour as packed RGBA.
using PointT = pcl::PointXYZRGBA;
using Cloud = pcl::PointCloud<PointT>;

}  // namespace rasor
