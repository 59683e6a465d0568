#!/usr/bin/env python3
"""Sums the JUnit XML results that catkin's gtests and rostests leave in a folder.

Prints one line per test file and a closing 'N passed, N failed, N skipped' line. Exits 1 when a
test failed or errored, when a result file is unreadable, or when no test ran at all.
"""
import os
import sys
import xml.etree.ElementTree as ET


def main(folder):
    passed = failed = skipped = 0
    broken = []
    for root, _, files in os.walk(folder):
        for name in sorted(files):
            if not name.endswith('.xml'):
                continue
            path = os.path.join(root, name)
            try:
                tree = ET.parse(path).getroot()
            except ET.ParseError as e:
                broken.append('%s: %s' % (path, e))
                continue
            suites = [tree] if tree.tag == 'testsuite' else tree.findall('testsuite')
            if tree.tag == 'testsuites' and not suites:
                suites = [tree]
            f_pass = f_fail = f_skip = 0
            for suite in suites:
                for case in suite.iter('testcase'):
                    if case.find('failure') is not None or case.find('error') is not None:
                        f_fail += 1
                        print('  FAILED %s.%s (%s)' % (case.get('classname'), case.get('name'), name))
                    elif case.find('skipped') is not None:
                        f_skip += 1
                    else:
                        f_pass += 1
            if f_pass + f_fail + f_skip == 0 and tree.get('errors', '0') != '0':
                f_fail += 1  # a rostest whose node crashed before any case ran
                print('  FAILED %s (no test case ran)' % name)
            print('%-70s %3d passed %3d failed %3d skipped' % (name, f_pass, f_fail, f_skip))
            passed, failed, skipped = passed + f_pass, failed + f_fail, skipped + f_skip
    for b in broken:
        print('unreadable result file: %s' % b)
    print('%d passed, %d failed, %d skipped' % (passed, failed + len(broken), skipped))
    return 1 if failed or broken or passed == 0 else 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1]))
