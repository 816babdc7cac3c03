#pragma once
// Text of the report's index.html: head (with @TITLE@), the drawing script, tail.
namespace hylivo::bench::detail {

extern const char* const kPageHead;
extern const char* const kPageScript;
extern const char* const kPageTail;

}  // namespace hylivo::bench::detail
