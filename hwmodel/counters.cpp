#include "hwmodel/counters.h"
