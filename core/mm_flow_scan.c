/* The lane scans of mm_flow's tiled matching, see mm_flow_scan.h. */
#include "mm_flow_scan.h"

/* Reorders a[0..n) so that a[0..k) are the k smallest (unsorted), 0 < k < n. */
void mm_flow_scan_select(uint64_t *a, int n, int k)
{
  int l = 0, r = n - 1;
  const int want = k - 1;
  while (r > l) {
    int m = l + (r - l) / 2;
    uint64_t x;
    if (a[m] < a[l])
      x = a[m], a[m] = a[l], a[l] = x;
    if (a[r] < a[l])
      x = a[r], a[r] = a[l], a[l] = x;
    if (a[r] < a[m])
      x = a[r], a[r] = a[m], a[m] = x;
    const uint64_t piv = a[m];
    int i = l, j = r;
    while (i <= j) {
      while (a[i] < piv)
        i++;
      while (piv < a[j])
        j--;
      if (i <= j) {
        x = a[i], a[i] = a[j], a[j] = x;
        i++;
        j--;
      }
    }
    if (want <= j)
      r = j;
    else if (want >= i)
      l = i;
    else
      break;
  }
}
