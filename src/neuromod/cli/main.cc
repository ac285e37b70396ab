#include <iostream>
int main() { std::cout << "neuromod\n"; return 0; }
