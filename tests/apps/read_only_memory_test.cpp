// A memory that cannot be written: on a read-only mount (a bind mount made read-only in a
// private mount namespace, `unshare -rm`: no root needed where user namespaces are allowed) and
// as a read-only file (mode 0444; root ignores file modes, so as root the commands run as user
// nobody). Every read command (recognize, categories, info, instances) answers exactly what it
// answered on the writable memory; every write (teach, correct, forget, rename, update-topics,
// compact, init beside it) is refused with one line and exit 1; the file is left byte for byte
// and no journal is left beside it.
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "cli_runner.h"

namespace oe3d::testing {
namespace {

class ReadOnlyMemory : public Cli {
  protected:
    // Runs the program with `args` behind `prefix` (a command that ends by running its
    // arguments), as Cli::Run does.
    CliResult RunBehind(const std::string& prefix, const std::vector<std::string>& args) {
        std::string command = prefix;
        command += ' ';
        command += Quote(OE3D_CLI_PATH);
        for (const auto& arg : args) {
            command += ' ';
            command += Quote(arg);
        }
        const auto out = dir_ / "stdout";
        const auto err = dir_ / "stderr";
        command += " > ";
        command += Quote(out.string());
        command += " 2> ";
        command += Quote(err.string());
        command += " < /dev/null";
        const int status = std::system(command.c_str());
        CliResult result;
        result.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
        result.out = Slurp(out);
        result.err = Slurp(err);
        return result;
    }

    // A hybrid memory of two categories in its own folder (made writable by everyone: only the
    // file, or the mount, is read-only), and the read commands' answers on it.
    void SetUp() override {
        data_ = FindData("restaurant20").value_or("");
        if (data_.empty()) return;
        folder_ = dir_ / "memory";
        std::filesystem::create_directories(folder_);
        std::filesystem::permissions(folder_, std::filesystem::perms::all);
        const auto pool = dir_ / "pool";
        for (const char* category : {"bowl", "cup"}) {
            std::filesystem::create_directories(pool / category);
            for (int i = 0; i < 2; ++i) {
                std::filesystem::create_symlink(View(data_, category, 40 + i),
                                                pool / category / (std::to_string(i) + ".pcd"));
            }
        }
        memory_ = (folder_ / "m.oe3d").string();
        ASSERT_EQ(Run({"init", memory_, "--method", "hybrid", "--pool", pool.string(),
                       "--shared-words", "30", "--topics", "10", "--specific-words", "10"})
                      .code,
                  0);
        for (const char* category : {"bowl", "cup"}) {
            ASSERT_EQ(
                Run({"teach", memory_, "--category", category, View(data_, category, 1)}).code, 0);
        }
        for (const auto& args : Reads()) {
            const auto result = Run(args);
            ASSERT_EQ(result.code, 0) << args[0] << ": " << result.err;
            answers_.push_back(result.out);
        }
        bytes_ = Slurp(memory_);
    }

    std::vector<std::vector<std::string>> Reads() const {
        return {{"recognize", memory_, View(data_, "cup", 5), "--json"},
                {"categories", memory_, "--json"},
                {"info", memory_, "--json"},
                {"instances", memory_, "--json"}};
    }

    // With `init`, also a new memory beside it (on a read-only mount).
    std::vector<std::vector<std::string>> Writes(bool init) const {
        std::vector<std::vector<std::string>> writes = {
            {"teach", memory_, "--category", "cup", View(data_, "cup", 2)},
            {"correct", memory_, "--category", "bowl", View(data_, "cup", 3)},
            {"forget", memory_, "--category", "cup"},
            {"rename", memory_, "cup", "mug"},
            {"update-topics", memory_},
            {"compact", memory_}};
        if (init) {
            writes.push_back({"init", (folder_ / "new.oe3d").string(), "--method", "bow", "--pool",
                              (dir_ / "pool").string(), "--shared-words", "30"});
        }
        return writes;
    }

    // Every read answers as before, every write is refused with one line naming the file.
    void ExpectReadsWorkAndWritesAreRefused(const std::string& prefix, bool init) {
        const auto reads = Reads();
        for (std::size_t r = 0; r < reads.size(); ++r) {
            const auto result = RunBehind(prefix, reads[r]);
            EXPECT_EQ(result.code, 0) << reads[r][0] << ": " << result.err;
            EXPECT_EQ(result.out, answers_[r]) << reads[r][0];
        }
        for (const auto& args : Writes(init)) {
            const auto result = RunBehind(prefix, args);
            ExpectOneLineError(result, 1, args[1]);
            EXPECT_EQ(Slurp(memory_), bytes_) << args[0] << " changed the file";
            for (const auto& entry : std::filesystem::directory_iterator(folder_)) {
                EXPECT_EQ(entry.path().filename(), "m.oe3d") << args[0] << " left it behind";
            }
        }
    }

    std::filesystem::path data_;
    std::filesystem::path folder_;
    std::string memory_;
    std::vector<std::string> answers_;
    std::string bytes_;
};

TEST_F(ReadOnlyMemory, OnAReadOnlyMountReadsWorkAndWritesAreRefused) {
    if (data_.empty()) OE3D_DATA_OR_SKIP("restaurant20");
    // Each command in a mount namespace of its own where the memory's folder is read-only.
    const std::string prefix =
        "unshare -rm sh -c 'mount --bind -o ro \"$0\" \"$0\" && exec \"$@\"' " +
        Quote(folder_.string());
    if (std::system((prefix + " true 2>/dev/null").c_str()) != 0) {
        GTEST_SKIP() << "no private mount namespace here (unshare -rm, mount --bind -o ro)";
    }
    // The mount is read-only indeed.
    EXPECT_NE(std::system(
                  (prefix + " touch " + Quote((folder_ / "x").string()) + " 2>/dev/null").c_str()),
              0);
    ExpectReadsWorkAndWritesAreRefused(prefix, true);
}

TEST_F(ReadOnlyMemory, AReadOnlyFileReadsWorkAndWritesAreRefused) {
    if (data_.empty()) OE3D_DATA_OR_SKIP("restaurant20");
    std::filesystem::permissions(memory_, std::filesystem::perms::owner_read |
                                              std::filesystem::perms::group_read |
                                              std::filesystem::perms::others_read);
    // Root writes a file of mode 0444 anyway: the commands run as nobody then.
    std::string prefix = "exec";
    if (::geteuid() == 0) {
        prefix = "setpriv --reuid=nobody --regid=nogroup --clear-groups";
        if (std::system((prefix + " true 2>/dev/null").c_str()) != 0) {
            GTEST_SKIP() << "running as root without setpriv: a 0444 file is writable";
        }
    }
    ExpectReadsWorkAndWritesAreRefused(prefix, false);
}

}  // namespace
}  // namespace oe3d::testing
