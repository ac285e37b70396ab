int neuromod_test_pch_anchor = 0;
