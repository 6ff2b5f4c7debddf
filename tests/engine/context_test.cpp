#include <cstdlib>
#include <cstring>

#include <gtest/gtest.h>

#include "engine/vk/check.h"
#include "engine/vk/context.h"

namespace skelgi::vk {
namespace {

std::unique_ptr<Context> make_context() {
    Result<std::unique_ptr<Context>> ctx = Context::create({.validation = true});
    if (!ctx) {
        ADD_FAILURE() << ctx.error().message;
        return nullptr;
    }
    return std::move(ctx).value();
}

TEST(Context, RunsOnLavapipeSoGoldenImagesCompareLikeWithLike) {
    std::unique_ptr<Context> ctx = make_context();
    ASSERT_TRUE(ctx);
    const char* any = std::getenv("SKELGI_ALLOW_ANY_DRIVER");
    if (any && std::strcmp(any, "1") == 0) GTEST_SKIP() << "SKELGI_ALLOW_ANY_DRIVER=1: running on " << ctx->driver_name;
    EXPECT_EQ(ctx->driver_id, VK_DRIVER_ID_MESA_LLVMPIPE)
        << "device " << ctx->properties.deviceName << " (driver " << ctx->driver_name
        << "); set SKELGI_ALLOW_ANY_DRIVER=1 to run on another driver (golden images will differ)";
    EXPECT_EQ(ctx->validation_counts().errors, 0u);
}

TEST(Context, MessengerCountsADeliberateValidationError) {
    std::unique_ptr<Context> ctx = make_context();
    ASSERT_TRUE(ctx);
    ASSERT_TRUE(ctx->validation);
    const std::uint32_t before = ctx->validation_counts().errors;
    // A zero-sized buffer is invalid (VUID-VkBufferCreateInfo-size-00912); the layer reports it and skips the call.
    VkBufferCreateInfo bi{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    bi.size = 0;
    bi.usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
    VkBuffer buffer = VK_NULL_HANDLE;
    const VkResult r = vkCreateBuffer(ctx->device, &bi, nullptr, &buffer);
    if (r == VK_SUCCESS && buffer) vkDestroyBuffer(ctx->device, buffer, nullptr);
    EXPECT_EQ(ctx->validation_counts().errors, before + 1);
    ASSERT_FALSE(ctx->validation_messages().empty());
    EXPECT_NE(ctx->validation_messages().back().find("VUID-VkBufferCreateInfo-size-00912"), std::string::npos)
        << ctx->validation_messages().back();
}

TEST(Context, ShadersAreFoundBesideTheExecutable) {
    std::unique_ptr<Context> ctx = make_context();
    ASSERT_TRUE(ctx);
    Result<VkShaderModule> module = ctx->load_shader("fullscreen.vert");
    ASSERT_TRUE(module) << module.error().message;
    vkDestroyShaderModule(ctx->device, *module, nullptr);
    Result<VkShaderModule> missing = ctx->load_shader("no-such-shader.frag");
    ASSERT_FALSE(missing);
    EXPECT_NE(missing.error().message.find("no-such-shader.frag.spv"), std::string::npos) << missing.error().message;
    EXPECT_EQ(ctx->validation_counts().errors, 0u);
}

TEST(Context, UnknownDeviceNameIsAClearError) {
    setenv("SKELGI_DEVICE", "no-such-gpu-anywhere", 1);
    Result<std::unique_ptr<Context>> ctx = Context::create({.validation = true});
    unsetenv("SKELGI_DEVICE");
    ASSERT_FALSE(ctx);
    EXPECT_NE(ctx.error().message.find("SKELGI_DEVICE=no-such-gpu-anywhere: no such device"), std::string::npos)
        << ctx.error().message;
}

TEST(Context, ResultNamesAreReadable) {
    EXPECT_STREQ(vk_result_name(VK_ERROR_DEVICE_LOST), "VK_ERROR_DEVICE_LOST");
    EXPECT_STREQ(vk_result_name(VK_ERROR_OUT_OF_DEVICE_MEMORY), "VK_ERROR_OUT_OF_DEVICE_MEMORY");
}

TEST(ContextDeathTest, FailedCheckAbortsWithFileLineAndName) {
    EXPECT_DEATH(VK_CHECK(VK_ERROR_DEVICE_LOST), "context_test.cpp:[0-9]+: VK_ERROR_DEVICE_LOST failed: VK_ERROR_DEVICE_LOST \\(the GPU was lost");
}

}  // namespace
}  // namespace skelgi::vk
