// Anchor so the torch object library is never empty while its folders fill in.
namespace neuromod::nn {
int placeholder_anchor = 0;
}
