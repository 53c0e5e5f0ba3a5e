// Natural order of file names (frame2 before frame10), shared by every tool that lists the frames
// of a sequence: giv (tools/cli.cpp), giv-metrics and giv-bench.
#ifndef GIV_METRICS_NATURAL_ORDER_HPP
#define GIV_METRICS_NATURAL_ORDER_HPP

#include <string>

namespace giv::metrics {

// "Less" in which runs of digits compare by value (any length: no integer conversion), then by
// fewer leading zeros; everything else compares by byte.
bool natural_less(const std::string& a, const std::string& b);

}  // namespace giv::metrics

#endif  // GIV_METRICS_NATURAL_ORDER_HPP
