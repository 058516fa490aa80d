# Shortcuts for ./run.sh (the README's commands).
.PHONY: setup verify test paper
setup:
	./run.sh setup
verify:
	./run.sh verify
test:
	./run.sh test
paper:
	./run.sh verify --suite paper --out report-paper
