// The kernel table (core/kernels.h): names and CUDA functions unique, and every CUDA function
// it names is a __global__ kernel of the planner's sources, so renaming one there fails here
// instead of dropping the kernel from the ncu validation.
#include "vapr/core/kernels.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

namespace vapr::core {
namespace {

TEST(Kernels, NamesAndCudaFunctionsAreUniqueAndFoundBack) {
  std::set<std::string> names, functions;
  for (const KernelNames& k : kKernels) {
    EXPECT_TRUE(names.insert(k.name).second) << k.name;
    EXPECT_TRUE(functions.insert(k.cuda_function).second) << k.cuda_function;
    EXPECT_EQ(kernel_of_cuda_function(k.cuda_function), k.kernel);
    EXPECT_STREQ(kernel_name(k.kernel), k.name);
  }
  EXPECT_FALSE(kernel_of_cuda_function("no_such_kernel").has_value());
}

TEST(Kernels, EveryCudaFunctionIsAKernelOfThePlannerSources) {
  std::string sources;
  for (const auto& e :
       std::filesystem::recursive_directory_iterator(std::filesystem::path(VAPR_SOURCE_DIR) / "planner")) {
    const std::string ext = e.path().extension().string();
    if (ext != ".cu" && ext != ".cuh") continue;
    std::ifstream in(e.path());
    std::stringstream text;
    text << in.rdbuf();
    sources += text.str();
  }
  ASSERT_FALSE(sources.empty());
  for (const KernelNames& k : kKernels)
    EXPECT_NE(sources.find(std::string(" ") + k.cuda_function + "("), std::string::npos)
        << k.cuda_function << " (" << k.name << ") is not defined under planner/";
}

}  // namespace
}  // namespace vapr::core
