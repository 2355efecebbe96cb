// A program outside the stwp tree, built against the installed package.
#include <cstdio>

#include "stwp/core/esdf.hpp"
#include "stwp/sim/office_map.hpp"

int main() {
  const stwp::OccupancyGrid office = stwp::MakeOfficeMap();
  const stwp::Esdf esdf(office);
  const double d = esdf.Distance(stwp::OfficeStart());
  if (office.empty() || !(d > 0.0)) {
    std::fprintf(stderr, "consumer: office start not free (distance %g)\n", d);
    return 1;
  }
  std::printf("consumer: office map %dx%d, start clearance %.3f m\n", office.width(),
              office.height(), d);
  return 0;
}
