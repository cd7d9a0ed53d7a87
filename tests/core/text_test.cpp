#include "gnssray/core/error.hpp"
#include "gnssray/core/io.hpp"
#include "gnssray/core/text.hpp"

#include "support/temp_dir.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <clocale>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>

using namespace gnssray;

TEST(Text, ParseDoubleStrict) {
  EXPECT_EQ(parseDouble(" 12.5 "), 12.5);
  EXPECT_EQ(parseDouble("-1.5e3"), -1500.0);
  EXPECT_EQ(parseDouble("+3"), 3.0);
  EXPECT_EQ(parseDouble("0.1D+01"), 1.0);
  EXPECT_FALSE(parseDouble(""));
  EXPECT_FALSE(parseDouble("1.2.3"));
  EXPECT_FALSE(parseDouble("12a"));
  EXPECT_FALSE(parseDouble("1,5"));
  EXPECT_FALSE(parseDouble("+-1"));
  EXPECT_EQ(parseInt(" 42"), 42);
  EXPECT_FALSE(parseInt("4.2"));
}

TEST(Text, LocaleIndependent) {
  // Under a decimal-comma locale (where installed) parsing and printing are unchanged.
  const char* old = std::setlocale(LC_ALL, nullptr);
  const std::string saved = old ? old : "C";
  if (!std::setlocale(LC_ALL, "de_DE.UTF-8")) {
    GTEST_SKIP() << "de_DE.UTF-8 locale not installed";
  }
  EXPECT_EQ(parseDouble("12.5"), 12.5);
  EXPECT_EQ(formatFixed(12.5, 2), "12.50");
  std::setlocale(LC_ALL, saved.c_str());
}

TEST(Text, FormatFixedNoNegativeZero) {
  EXPECT_EQ(formatFixed(-0.0001, 2), "0.00");
  EXPECT_EQ(formatFixed(-1.005, 1), "-1.0");
}

TEST(Io, AtomicFileLeavesNothingOnFailure) {
  const test::TempDir tmp;
  const auto& dir = tmp.path();
  const auto target = dir / "out.txt";
  {
    AtomicFile f(target);
    f.stream() << "partial";
    // destroyed without commit: as if an exception unwound the writer
  }
  EXPECT_FALSE(std::filesystem::exists(target));
  EXPECT_TRUE(std::filesystem::is_empty(dir));
  writeFileAtomic(target, "done\n");
  EXPECT_EQ(readTextFile(target), "done\n");
  EXPECT_THROW(readTextFile(dir), InputError);
  EXPECT_THROW(readTextFile(dir / "missing"), InputError);
  std::filesystem::remove_all(dir);
}

// Outputs are checked before the work that fills them: each case below is a wrong -o a user
// could give, and the check must say which folder is wrong, leaving no file behind.
TEST(Io, OutputsAreCheckedBeforeTheWork) {
  const test::TempDir tmp;
  const auto dir = tmp.path();
  EXPECT_NO_THROW(requireWritableFile(dir / "out.tif"));
  EXPECT_TRUE(std::filesystem::is_empty(dir)); // the probe file is gone
  try {
    requireWritableFile(dir / "missing" / "out.tif");
    ADD_FAILURE() << "a file in a missing folder passed";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("the folder " + (dir / "missing").string() + " does not exist"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(requireWritableFile(dir), Error); // a folder is not a file name
  EXPECT_NO_THROW(requireWritableFile("/dev/null"));
  EXPECT_NO_THROW(requireOutputFolder(dir / "a" / "b"));
  EXPECT_TRUE(std::filesystem::is_directory(dir / "a" / "b"));
  EXPECT_TRUE(std::filesystem::is_empty(dir / "a" / "b"));
  writeFileAtomic(dir / "file", "x");
  EXPECT_THROW(requireOutputFolder(dir / "file"), Error);
  EXPECT_THROW(requireOutputFolder(dir / "file" / "sub"), Error);
  if (::geteuid() != 0) { // root writes anywhere; the read-only case needs an ordinary user
    std::filesystem::create_directory(dir / "ro");
    std::filesystem::permissions(dir / "ro", std::filesystem::perms::owner_read | std::filesystem::perms::owner_exec);
    EXPECT_THROW(requireWritableFile(dir / "ro" / "out.csv"), Error);
    std::filesystem::permissions(dir / "ro", std::filesystem::perms::owner_all);
  }
}

// An output given as a FIFO (or a device such as /dev/null) is written in place: renaming a
// temporary file over it would replace the FIFO or device with a regular file (as root,
// `-o /dev/null` once turned this machine's /dev/null into one).
TEST(Io, AtomicFileWritesAFifoInPlace) {
  const test::TempDir tmp;
  const auto fifo = tmp.path() / "out.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  ASSERT_TRUE(isSpecialFile(fifo));
  EXPECT_FALSE(isSpecialFile(tmp.path()));
  EXPECT_FALSE(isSpecialFile(tmp.path() / "missing"));
  std::string received;
  std::thread reader([&] {
    std::ifstream in(fifo);
    received.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  });
  writeFileAtomic(fifo, "through the pipe\n");
  reader.join();
  EXPECT_EQ(received, "through the pipe\n");
  EXPECT_TRUE(std::filesystem::is_fifo(fifo));
  std::size_t entries = 0;
  for (const auto& e : std::filesystem::directory_iterator(tmp.path())) {
    (void)e;
    ++entries;
  }
  EXPECT_EQ(entries, 1u); // no temporary file beside it
}

// The shared text helpers against literal expectations written out by hand.
TEST(Text, ToLowerIsAsciiOnly) {
  EXPECT_EQ(toLower("LAS .LAZ Enu:47"), "las .laz enu:47");
  EXPECT_EQ(toLower(""), "");
  // Bytes outside A-Z (UTF-8 'Ä' = C3 84, '@' and '[' next to the letters) are untouched.
  EXPECT_EQ(toLower("\xC3\x84@[Z"), "\xC3\x84@[z");
  // Under another locale nothing changes.
  const char* old = std::setlocale(LC_ALL, nullptr);
  const std::string saved = old ? old : "C";
  if (std::setlocale(LC_ALL, "tr_TR.UTF-8")) {
    EXPECT_EQ(toLower("GPS IRN"), "gps irn"); // no dotless i
    std::setlocale(LC_ALL, saved.c_str());
  }
}

TEST(Text, PrintableEscapesControlBytesAndCuts) {
  EXPECT_EQ(printable(std::string{'a', '\0', 'b', '\t', 'c', '\x7f', 'd', '\x1b'}), "a\\x00b\\x09c\\x7fd\\x1b");
  EXPECT_EQ(printable("\xC3\x84"), "\xC3\x84");           // U+00C4: well-formed UTF-8 kept
  EXPECT_EQ(printable("\xE2\x82\xAC!"), "\xE2\x82\xAC!"); // U+20AC, 3 bytes
  EXPECT_EQ(printable("\xC2\x9B"
                      "2J"),
            "\\xc2\\x9b2J"); // U+009B is the C1 CSI control
  EXPECT_EQ(printable("\xC3"
                      "A"),
            "\\xc3A");                                     // lead byte without continuation
  EXPECT_EQ(printable("\xC0\x81"), "\\xc0\\x81");          // overlong form of U+0001
  EXPECT_EQ(printable("\xED\xA0\x80"), "\\xed\\xa0\\x80"); // a UTF-16 surrogate
  EXPECT_EQ(printable("\xff\xfe"), "\\xff\\xfe");
  EXPECT_EQ(printable("abcdef", 4), "abcd...");
  EXPECT_EQ(printable("abcd", 4), "abcd");
  EXPECT_EQ(printable("ab\xC3\x84", 3), "ab..."); // never cut inside a character
  EXPECT_EQ(printable(std::string(81, 'x')), std::string(80, 'x') + "...");
}

TEST(Text, PrintableMessageKeepsLinesAndCutsLongMessages) {
  EXPECT_EQ(printableMessage("line 1\nline\r 2\0"), "line 1\nline\\x0d 2");
  EXPECT_EQ(printableMessage(std::string("a\0b", 3)), "a\\x00b");
  const std::string cut = printableMessage(std::string(kMaxMessageBytes + 1, 'x'));
  EXPECT_EQ(cut, std::string(kMaxMessageBytes, 'x') + "... (message cut at 2000 bytes)");
}

TEST(Text, EveryErrorMessageIsPrintable) {
  // The escaping is in the Error constructor, so a reader that quotes raw bytes cannot leak them.
  const InputError e("f.sp3", 3, std::string("got '\x1b[2J\0'", 11));
  EXPECT_STREQ(e.what(), "f.sp3:3: got '\\x1b[2J\\x00'");
  EXPECT_STREQ(ConfigurationError("bad \x07").what(), "bad \\x07");
}

TEST(Text, EscapeBytesShowsHex) {
  EXPECT_EQ(escapeBytes("LASF"), "LASF");
  EXPECT_EQ(escapeBytes(std::string("\0\x1f ~\x7f\xff", 6)), "\\x00\\x1f ~\\x7f\\xff");
}

TEST(Text, XmlEscapeReplacesTheFourSpecials) {
  EXPECT_EQ(xmlEscape("a < b && \"c\" > d'"), "a &lt; b &amp;&amp; &quot;c&quot; &gt; d'");
  EXPECT_EQ(xmlEscape("plain"), "plain");
}

TEST(Text, JoinPutsTheSeparatorBetweenItems) {
  EXPECT_EQ(join(std::vector<std::string>{}), "");
  EXPECT_EQ(join(std::vector<std::string>{"one"}), "one");
  EXPECT_EQ(join(std::vector<std::string>{"a", "", "c"}), "a, , c");
  EXPECT_EQ(join(std::vector<std::string>{"x", "y"}, " | "), "x | y");
  struct Named {
    std::string name;
  };
  EXPECT_EQ(join(std::vector<Named>{{"wall"}, {"slab"}}, ", ", &Named::name), "wall, slab");
  EXPECT_EQ(join(std::vector<int>{1, 2, 3}, "+", [](int v) { return std::to_string(v); }), "1+2+3");
}

TEST(Base64, Rfc4648Vectors) {
  EXPECT_EQ(base64(""), "");
  EXPECT_EQ(base64("f"), "Zg==");
  EXPECT_EQ(base64("fo"), "Zm8=");
  EXPECT_EQ(base64("foo"), "Zm9v");
  EXPECT_EQ(base64("foob"), "Zm9vYg==");
  EXPECT_EQ(base64("fooba"), "Zm9vYmE=");
  EXPECT_EQ(base64("foobar"), "Zm9vYmFy");
  EXPECT_EQ(base64(std::string("\xff\x00\x10", 3)), "/wAQ");
}
