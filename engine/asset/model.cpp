#include "deixis/asset/model.hpp"  // compiles the shared asset model header on its own
