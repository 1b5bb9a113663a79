// The driver of the fuzz targets in builds without libFuzzer (GCC, the normal test suite):
// every file of the given corpora is run once, then `--runs` inputs made by mutating them
// (bit flips, interesting bytes and numbers, dictionary tokens, erased, duplicated and spliced
// ranges), from a fixed seed so that a failure reproduces. Under the sanitizer build this is a
// short fuzz run of the real targets; the long runs use libFuzzer (scripts/fuzz.sh).
//
//   fuzz_<target> [--runs N] [--max-seconds S] [--seed S] [--max-len BYTES] [--dict FILE]
//                 CORPUS_DIR_OR_FILE...
//
// A crash or sanitizer report stops the process; the input that caused it is written first to
// `fuzz-crash-<target>.bin` in the working directory (from a signal handler, or the sanitizer's
// death callback), ready to add to tests/fuzz/regressions/<target>/.
#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <fcntl.h>
#include <unistd.h>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);
extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) __attribute__((weak));
extern "C" void __sanitizer_set_death_callback(void (*callback)()) __attribute__((weak));

namespace {

namespace fs = std::filesystem;

// What the crash handlers write out: set before every run, read only by the handlers.
const uint8_t* g_current = nullptr;
size_t g_current_size = 0;
char g_crash_path[512] = "fuzz-crash.bin";

void DumpCurrentInput() {
  if (g_current == nullptr) return;
  const int fd = ::open(g_crash_path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) return;
  size_t done = 0;
  while (done < g_current_size) {
    const ssize_t n = ::write(fd, g_current + done, g_current_size - done);
    if (n <= 0) break;
    done += static_cast<size_t>(n);
  }
  ::close(fd);
  static const char kNote[] = "fuzz: the failing input was written to ";
  [[maybe_unused]] ssize_t w = ::write(2, kNote, sizeof(kNote) - 1);
  w = ::write(2, g_crash_path, std::strlen(g_crash_path));
  w = ::write(2, "\n", 1);
}

void OnFatalSignal(int sig) {
  DumpCurrentInput();
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

struct Options {
  long runs = 2000;
  double max_seconds = 10;
  uint64_t seed = 1;
  size_t max_len = 4096;
  std::vector<std::string> dicts;
  std::vector<std::string> inputs;
};

[[noreturn]] void Usage(const char* argv0, const std::string& why) {
  std::cerr << argv0 << ": " << why << "\nusage: " << argv0
            << " [--runs N] [--max-seconds S] [--seed S] [--max-len BYTES] [--dict FILE] CORPUS...\n";
  std::exit(2);
}

std::vector<uint8_t> ReadBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// libFuzzer's dictionary format: one token per line, "name=\"value\"" or "\"value\"", with
// \xNN and \\ escapes; '#' starts a comment.
std::vector<std::string> ReadDictionary(const fs::path& path) {
  std::vector<std::string> tokens;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    const size_t open = line.find('"');
    const size_t close = line.rfind('"');
    if (line.empty() || line[0] == '#' || open == std::string::npos || close <= open) continue;
    std::string token;
    for (size_t i = open + 1; i < close; ++i) {
      if (line[i] == '\\' && i + 1 < close) {
        if (line[i + 1] == 'x' && i + 3 < close) {
          token.push_back(static_cast<char>(std::stoi(line.substr(i + 2, 2), nullptr, 16)));
          i += 3;
        } else {
          token.push_back(line[++i]);
        }
      } else {
        token.push_back(line[i]);
      }
    }
    if (!token.empty()) tokens.push_back(token);
  }
  return tokens;
}

class Mutator {
 public:
  Mutator(uint64_t seed, std::vector<std::string> dictionary, size_t max_len)
      : rng_(seed), dictionary_(std::move(dictionary)), max_len_(max_len) {}

  // Applies one to four random mutations to `data`; `other` is a second corpus entry to splice.
  void Mutate(std::vector<uint8_t>* data, const std::vector<uint8_t>& other) {
    const int count = 1 + static_cast<int>(Below(4));
    for (int i = 0; i < count; ++i) MutateOnce(data, other);
    if (data->size() > max_len_) data->resize(max_len_);
  }

 private:
  size_t Below(size_t n) { return n == 0 ? 0 : std::uniform_int_distribution<size_t>(0, n - 1)(rng_); }

  void Insert(std::vector<uint8_t>* data, size_t at, const uint8_t* bytes, size_t n) {
    data->insert(data->begin() + static_cast<std::ptrdiff_t>(at), bytes, bytes + n);
  }

  void MutateOnce(std::vector<uint8_t>* data, const std::vector<uint8_t>& other) {
    static constexpr uint8_t kInteresting[] = {0, 1, 0x7f, 0x80, 0xff, '-', '.', ',', ' ', '\n', '"', '{', '}', '[', ']', '0', '9', 'e'};
    static const char* const kNumbers[] = {"0", "-1", "1e308", "-1e308", "nan", "inf", "-inf", "1e-320", "2147483648",
                                           "-2147483649", "9999999999999999999", "0.0000001", "65536", "1.5"};
    const size_t size = data->size();
    switch (Below(9)) {
      case 0:  // flip a bit
        if (size > 0) (*data)[Below(size)] ^= static_cast<uint8_t>(1u << Below(8));
        break;
      case 1:  // an interesting byte
        if (size > 0) (*data)[Below(size)] = kInteresting[Below(std::size(kInteresting))];
        break;
      case 2: {  // erase a range
        if (size == 0) break;
        const size_t at = Below(size);
        const size_t n = 1 + Below(std::min<size_t>(size - at, 64));
        data->erase(data->begin() + static_cast<std::ptrdiff_t>(at), data->begin() + static_cast<std::ptrdiff_t>(at + n));
        break;
      }
      case 3: {  // duplicate a range
        if (size == 0) break;
        const size_t at = Below(size);
        const size_t n = 1 + Below(std::min<size_t>(size - at, 256));
        const std::vector<uint8_t> copy(data->begin() + static_cast<std::ptrdiff_t>(at),
                                        data->begin() + static_cast<std::ptrdiff_t>(at + n));
        Insert(data, Below(size + 1), copy.data(), copy.size());
        break;
      }
      case 4: {  // a dictionary token
        if (dictionary_.empty()) break;
        const std::string& t = dictionary_[Below(dictionary_.size())];
        Insert(data, Below(size + 1), reinterpret_cast<const uint8_t*>(t.data()), t.size());
        break;
      }
      case 5: {  // a number where a digit was
        std::vector<size_t> digits;
        for (size_t i = 0; i < size; ++i)
          if ((*data)[i] >= '0' && (*data)[i] <= '9') digits.push_back(i);
        if (digits.empty()) break;
        size_t begin = digits[Below(digits.size())];
        size_t end = begin;
        while (begin > 0 && ((*data)[begin - 1] >= '0' && (*data)[begin - 1] <= '9')) --begin;
        while (end < size && (((*data)[end] >= '0' && (*data)[end] <= '9') || (*data)[end] == '.')) ++end;
        const std::string n = kNumbers[Below(std::size(kNumbers))];
        data->erase(data->begin() + static_cast<std::ptrdiff_t>(begin), data->begin() + static_cast<std::ptrdiff_t>(end));
        Insert(data, begin, reinterpret_cast<const uint8_t*>(n.data()), n.size());
        break;
      }
      case 6: {  // splice: a prefix of this entry, then a suffix of another
        if (other.empty()) break;
        data->resize(Below(size + 1));
        const size_t from = Below(other.size());
        data->insert(data->end(), other.begin() + static_cast<std::ptrdiff_t>(from), other.end());
        break;
      }
      case 7:  // truncate
        data->resize(Below(size + 1));
        break;
      default: {  // random bytes
        uint8_t bytes[8];
        const size_t n = 1 + Below(sizeof(bytes));
        for (size_t i = 0; i < n; ++i) bytes[i] = static_cast<uint8_t>(Below(256));
        Insert(data, Below(size + 1), bytes, n);
        break;
      }
    }
  }

  std::mt19937_64 rng_;
  std::vector<std::string> dictionary_;
  size_t max_len_;
};

void RunOne(const std::vector<uint8_t>& input) {
  g_current = input.data();
  g_current_size = input.size();
  // A copy in a buffer of exactly the input's size, so that a read past its end is caught by
  // the address sanitizer as libFuzzer would.
  std::unique_ptr<uint8_t[]> exact(new uint8_t[std::max<size_t>(input.size(), 1)]);
  std::copy(input.begin(), input.end(), exact.get());
  LLVMFuzzerTestOneInput(exact.get(), input.size());
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) Usage(argv[0], arg + " needs a value");
      return argv[++i];
    };
    try {
      if (arg == "--runs") options.runs = std::stol(value());
      else if (arg == "--max-seconds") options.max_seconds = std::stod(value());
      else if (arg == "--seed") options.seed = std::stoull(value());
      else if (arg == "--max-len") options.max_len = std::stoul(value());
      else if (arg == "--dict") options.dicts.push_back(value());
      else if (arg.rfind("--", 0) == 0) Usage(argv[0], "unknown option " + arg);
      else options.inputs.push_back(arg);
    } catch (const std::exception&) {
      Usage(argv[0], "bad value for " + arg);
    }
  }
  if (options.inputs.empty()) Usage(argv[0], "no corpus given");

  const std::string target = fs::path(argv[0]).filename().string();
  std::snprintf(g_crash_path, sizeof(g_crash_path), "fuzz-crash-%s.bin", target.c_str());
  for (int s : {SIGSEGV, SIGABRT, SIGFPE, SIGILL, SIGBUS}) std::signal(s, OnFatalSignal);
  if (__sanitizer_set_death_callback != nullptr) __sanitizer_set_death_callback(DumpCurrentInput);
  if (LLVMFuzzerInitialize != nullptr) LLVMFuzzerInitialize(&argc, &argv);

  std::vector<std::string> dictionary;
  for (const std::string& d : options.dicts) {
    if (!fs::is_regular_file(d)) Usage(argv[0], "dictionary '" + d + "' is not a file");
    const std::vector<std::string> tokens = ReadDictionary(d);
    dictionary.insert(dictionary.end(), tokens.begin(), tokens.end());
  }

  std::vector<std::vector<uint8_t>> corpus;
  for (const std::string& input : options.inputs) {
    std::error_code ec;
    if (fs::is_directory(input, ec)) {
      std::vector<fs::path> files;
      for (const auto& entry : fs::recursive_directory_iterator(input, ec))
        if (entry.is_regular_file()) files.push_back(entry.path());
      std::sort(files.begin(), files.end());  // a fixed order: the run reproduces
      for (const fs::path& f : files) corpus.push_back(ReadBytes(f));
    } else if (fs::is_regular_file(input, ec)) {
      corpus.push_back(ReadBytes(input));
    } else {
      std::cerr << target << ": corpus '" << input << "' is neither a file nor a folder (skipped)\n";
    }
  }
  if (corpus.empty()) Usage(argv[0], "the corpora hold no file");

  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  for (const auto& input : corpus) RunOne(input);
  const size_t seeds = corpus.size();

  Mutator mutator(options.seed, std::move(dictionary), options.max_len);
  std::mt19937_64 pick(options.seed + 1);
  long runs = 0;
  std::vector<uint8_t> input;
  for (; runs < options.runs && elapsed() < options.max_seconds; ++runs) {
    const size_t a = std::uniform_int_distribution<size_t>(0, corpus.size() - 1)(pick);
    const size_t b = std::uniform_int_distribution<size_t>(0, corpus.size() - 1)(pick);
    input = corpus[a];
    mutator.Mutate(&input, corpus[b]);
    RunOne(input);
    // Keep some mutants as parents, so that mutations stack up over the run (bounded pool).
    if (runs % 8 == 0 && corpus.size() < seeds + 512) corpus.push_back(input);
  }
  g_current = nullptr;
  std::cout << target << ": " << seeds << " corpus inputs and " << runs << " mutated inputs in " << elapsed()
            << " s, no crash\n";
  return 0;
}
