#include "deixis/core/error.hpp"
