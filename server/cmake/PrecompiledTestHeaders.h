// The tests' precompiled headers (cmake/PrecompiledHeaders.cmake): the libraries' and GoogleTest.
#pragma once

#include "PrecompiledHeaders.h"

#include <gtest/gtest.h>
