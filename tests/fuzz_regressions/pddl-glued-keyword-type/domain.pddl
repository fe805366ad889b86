(define (domain d)
  (:requirements :typing)
  (:types location)
  (:predicates (at ?l -:location)))
