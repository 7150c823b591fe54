#pragma once
/// Small helpers for messages and reports that read right: "an obstacle",
/// "1 trolley" / "3 trolleys", numbers rounded for people.

#include <string>

namespace trolleybot {

/// "an obstacle", "a wall": the indefinite article English puts before `word`
/// (by its first letter; good enough for the words our messages use).
std::string withArticle(const std::string& word);

/// "1 trolley", "0 trolleys", "3 boxes" (`plural` defaults to singular + "s").
std::string countOf(long long n, const std::string& singular, const std::string& plural = "");

/// `x` with `digits` digits after the point ("98.99", "5.56").
std::string fixed(double x, int digits);

/// `s` as a JSON string literal, quotes included (`"` and `\` escaped, newlines as \n).
std::string jsonString(const std::string& s);

}  // namespace trolleybot
