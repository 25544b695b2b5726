# Eval module: decimation, 1:4 subdivision, surface sampling, mesh metrics, MES.
r3m_add_test_suite(r3m_eval_tests test_eval.cpp test_mes.cpp test_protocols.cpp)
