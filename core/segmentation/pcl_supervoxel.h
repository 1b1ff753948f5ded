#pragma once
/// Declares the one shared_ptr disposer of pcl::Supervoxel<PointT> that RASOR defines (in
/// lccp.cpp, where the reason is documented): every unit that keeps supervoxels in shared
/// pointers includes this header, so none of them instantiates the mismatching default disposer.
#include <pcl/segmentation/supervoxel_clustering.h>

#include <memory>

#include "core/io/scan.h"

#if defined(__GLIBCXX__)
template <>
void std::_Sp_counted_ptr<pcl::Supervoxel<rasor::PointT>*, __gnu_cxx::_S_atomic>::_M_dispose() noexcept;
#endif
